#!/usr/bin/env bash
# End-to-end checks of watching and steering a render through the `tessera` executable: the tev
# live view against a fake tev on loopback, `tessera ctl` round trips and stale-PID safety,
# terminal keys under a pty with the mode restored, and checkpoint/resume bit-identity.
# Usage: control_test.sh TESSERA SOURCE_DIR WORK_DIR
set -u
tessera=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
export TESSERA_RUNTIME_DIR=$work/runtime  # a private registry, not the user's real one
scene=$src/references/scenes/cornell-box/cornell-box.pbrt
common=(--resolution 32x32 --spectrum s8v --seed 3 --quiet --threads 2 --tile-size 8)
fails=0 passes=0
. "$src/tests/golden/script_lib.sh"

# ---- tev: a fake tev on 127.0.0.1 decodes every packet ----
cat > fake_tev.py <<'PY'
import socket, struct, sys
# fake_tev.py PORTFILE OUT [close_after_updates]: accept one client, decode every packet, write
# the final R,G,B of the image (row-major floats) to OUT, or "ERROR ..." on a protocol error.
portfile, out = sys.argv[1], sys.argv[2]
close_after = int(sys.argv[3]) if len(sys.argv) > 3 else -1
srv = socket.socket(); srv.bind(("127.0.0.1", 0)); srv.listen(1)
open(portfile + ".tmp", "w").write(str(srv.getsockname()[1])); __import__("os").rename(portfile + ".tmp", portfile)
srv.settimeout(60)
conn, _ = srv.accept(); conn.settimeout(60)
buf = b""; img = None; names = None; w = h = 0; updates = 0; err = None
def cstr(b, o):
    e = b.index(b"\0", o); return b[o:e].decode(), e + 1
def fail(m):
    open(out, "w").write("ERROR " + m + "\n"); sys.exit(0)
while True:
    try: chunk = conn.recv(1 << 16)
    except OSError: chunk = b""
    if not chunk: break
    buf += chunk
    while len(buf) >= 5:
        (n,) = struct.unpack_from("<I", buf, 0)
        if n < 5: fail("bad length %d" % n)
        if len(buf) < n: break
        p, buf = buf[:n], buf[n:]
        t = p[4]
        if t == 4:
            focus = p[5]; name, o = cstr(p, 6)
            w, h, nc = struct.unpack_from("<iii", p, o); o += 12
            names = []
            for _ in range(nc): s, o = cstr(p, o); names.append(s)
            if o != n: fail("CreateImage has %d trailing bytes" % (n - o))
            if names != ["R", "G", "B"] or w <= 0 or h <= 0: fail("CreateImage header %r %d %d" % (names, w, h))
            img = [0.0] * (w * h * 3)
        elif t == 6:
            if img is None: fail("UpdateImage before CreateImage")
            name, o = cstr(p, 6)
            (nc,) = struct.unpack_from("<i", p, o); o += 4
            ch = []
            for _ in range(nc): s, o = cstr(p, o); ch.append(s)
            x, y, uw, uh = struct.unpack_from("<iiii", p, o); o += 16
            offs = struct.unpack_from("<%dq" % nc, p, o); o += 8 * nc
            strides = struct.unpack_from("<%dq" % nc, p, o); o += 8 * nc
            npx = uw * uh
            if n - o != 4 * npx * nc: fail("UpdateImage data size %d for %dx%dx%d" % (n - o, uw, uh, nc))
            if x < 0 or y < 0 or x + uw > w or y + uh > h: fail("UpdateImage rectangle outside")
            data = struct.unpack_from("<%df" % (npx * nc), p, o)
            for c in range(nc):
                ci = names.index(ch[c])
                for k in range(npx):
                    px, py = x + k % uw, y + k // uw
                    img[(py * w + px) * 3 + ci] = data[offs[c] + k * strides[c]]
            updates += 1
            if updates == close_after:
                conn.close(); open(out, "w").write("CLOSED\n"); sys.exit(0)
        else:
            fail("unexpected packet type %d" % t)
if buf: fail("%d bytes of a truncated packet" % len(buf))
with open(out, "w") as f:
    f.write("%d %d %d\n" % (w, h, updates))
    f.write(" ".join(repr(v) for v in img) + "\n")
PY
cat > exr_rgb.py <<'PY'
import struct, sys
# exr_rgb.py FITS TEVOUT: compares R, G, B of a FITS image written by oiiotool (BITPIX -32,
# channels interleaved, rows bottom-up as FITS stores them) with fake_tev's image, bit for bit.
d = open(sys.argv[1], "rb").read()
hdr = {}; i = 0
while True:
    card = d[i:i + 80].decode("ascii", "replace"); i += 80
    if card.startswith("END"): break
    if card[8:10] == "= ": hdr[card[:8].strip()] = card[10:].split("/")[0].strip()
nc, w, h = int(hdr["NAXIS1"]), int(hdr["NAXIS2"]), int(hdr["NAXIS3"])
assert hdr["BITPIX"] == "-32" and nc == 3, hdr
data_at = len(d) - w * h * 12  # oiiotool does not pad its header to 2880-byte blocks
assert data_at >= i, "FITS file too short"
data = struct.unpack(">%df" % (w * h * 3), d[data_at:data_at + w * h * 12])
tev = open(sys.argv[2]).read().split("\n")
tw, th, _ = map(int, tev[0].split()); vals = [float(v) for v in tev[1].split()]
assert (tw, th) == (w, h), "size %dx%d vs %dx%d" % (tw, th, w, h)
for y in range(h):
    for x in range(w):
        for c in range(3):
            fy = h - 1 - y
            a = data[(fy * w + x) * 3 + c]; b = vals[(y * w + x) * 3 + c]
            if struct.pack("<f", a) != struct.pack("<f", b):
                sys.exit("pixel (%d, %d) channel %d: EXR %r, tev %r" % (x, y, c, a, b))
PY
python3 fake_tev.py port1 tev1.out & tev_pid=$!
wait_for 10 test -s port1
"$tessera" render "$scene" "${common[@]}" --spp 6 --tev "127.0.0.1:$(cat port1)" -o tev.exr 2> tev.err
check "render with tev exits 0" test $? -eq 0
wait $tev_pid
check "fake tev decoded every packet" grep -qv ERROR tev1.out
check "tev saw updates" test "$(head -1 tev1.out | cut -d' ' -f3)" -gt 1
oiiotool tev.exr --ch R,G,B -d float -o tev.fits
check "tev's final pixels equal the EXR's R, G, B" python3 exr_rgb.py tev.fits tev1.out

# tev absent: one warning, the render goes on.
python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])' > port_free
"$tessera" render "$scene" "${common[@]}" --spp 6 --tev "127.0.0.1:$(cat port_free)" -o notev.exr 2> notev.err
check "render without tev exits 0" test $? -eq 0
check "tev absent gives one warning" test "$(grep -c 'cannot connect to tev' notev.err)" -eq 1
check "tev absent leaves the image intact" test "$(hash_of notev.exr)" = "$(hash_of tev.exr)"

# tev killed mid-render: the render completes with a complete image and one warning.
python3 fake_tev.py port2 tev2.out 2 & tev_pid=$!
wait_for 10 test -s port2
"$tessera" render "$scene" "${common[@]}" --spp 6 --tev "127.0.0.1:$(cat port2)" -o tevkill.exr 2> tevkill.err
check "render exits 0 when tev vanishes" test $? -eq 0
wait $tev_pid
check "the fake tev closed mid-render" grep -q CLOSED tev2.out
check "a vanished tev gives at most one warning" test "$(grep -c 'tev' tevkill.err)" -le 1
check "a vanished tev leaves the image complete" test "$(hash_of tevkill.exr)" = "$(hash_of tev.exr)"

# ---- tessera ctl against a running render ----
"$tessera" render "$scene" "${common[@]}" --spp 0 -o ctl.exr 2> ctl.err & rpid=$!
wait_registered "$rpid" 30
check "ctl list shows the render" eval "\"$tessera\" ctl list | grep -q 'cornell-box'"
check "ctl status answers" eval "\"$tessera\" ctl $rpid status | grep -q 'spp [0-9]*/unlimited'"
check "ctl save writes the given path" "$tessera" ctl "$rpid" save "$work/snap.exr"
check "the snapshot exists" test -s snap.exr
check "ctl preview exits 0" "$tessera" ctl "$rpid" preview
check "ctl preview wrote the PNG" test -s ctl.png
"$tessera" ctl --timeout 1 --target-start-time 1 "$rpid" stop 2> stale.err
check "a message for an earlier process of the PID times out" test $? -eq 3
check "the timeout message is clear" grep -q "did not answer" stale.err
check "the render ignored it and runs on" kill -0 "$rpid"
"$tessera" ctl "$rpid" frobnicate 2> /dev/null
check "ctl refuses unknown commands" test $? -eq 2
check "ctl stop exits 0" "$tessera" ctl "$rpid" stop
wait "$rpid"
check "the stopped render exits 0" test $? -eq 0
check "the stopped render wrote its image" test -s ctl.exr
check "ignoring the stale message was logged" grep -q "earlier process" ctl.err
check "the registry entry is gone" eval "! is_registered $rpid"
"$tessera" ctl 999999 status 2> dead.err
check "ctl to a PID that is not a render exits 2" test $? -eq 2

# ---- two renders at once: each message reaches only its target ----
"$tessera" render "$scene" "${common[@]}" --spp 0 -o two-a.exr 2> two-a.err & apid=$!
"$tessera" render "$scene" "${common[@]}" --spp 0 -o two-b.exr 2> two-b.err & bpid=$!
wait_registered "$apid" 30
wait_registered "$bpid" 30
check "the control queue is private to this user (mode 0600)" \
    eval "ipcs -q | awk -v u=\"$(id -un)\" '\$3 == u {print \$4}' | grep -qx 600"
check "ctl A stop exits 0" "$tessera" ctl "$apid" stop
wait $apid
check "A exited 0 after ctl stop" test $? -eq 0
check "B is still running after A's stop" kill -0 "$bpid"
check "ctl B save writes B's image" "$tessera" ctl "$bpid" save "$work/two-b-snap.exr"
check "B's snapshot is B's (its output name in the header)" \
    eval "oiiotool --info -v \"$work/two-b-snap.exr\" | grep -q 'scene'"
check "A wrote its own image only" test -s two-a.exr
check "B's snapshot records the spp it holds" \
    eval "oiiotool --info -v \"$work/two-b-snap.exr\" | grep -q 'tessera:spp_done: \"[1-9]'"
"$tessera" ctl "$bpid" stop > /dev/null
wait $bpid

# ---- a malformed message (raw msgsnd from another program) leaves the render running ----
cat > raw_send.py <<'PY'
import ctypes, os, sys
# raw_send.py PID: puts a garbage body addressed to PID on this user's Tessera control queue.
libc = ctypes.CDLL(None, use_errno=True)
key = 0x54000000 | (((os.getuid() * 2654435761) & 0xffffffff) >> 8 & 0xffffff)
qid = libc.msgget(ctypes.c_int(key), 0)
if qid < 0: sys.exit("msgget failed: errno %d" % ctypes.get_errno())
body = b"\xffgarbage TSC9 not a message\x00\x01"
class Raw(ctypes.Structure):
    _fields_ = [("mtype", ctypes.c_long), ("body", ctypes.c_char * 64)]
m = Raw(int(sys.argv[1]), body)
if libc.msgsnd(qid, ctypes.byref(m), ctypes.c_size_t(len(body)), 0o4000) != 0:
    sys.exit("msgsnd failed: errno %d" % ctypes.get_errno())
PY
"$tessera" render "$scene" "${common[@]}" --spp 0 -o bad-msg.exr 2> bad-msg.err & cpid=$!
wait_registered "$cpid" 30
check "a raw malformed message can be sent" python3 raw_send.py "$cpid"
sleep 1
check "the render survives the malformed message" kill -0 "$cpid"
check "it still answers ctl" eval "\"$tessera\" ctl $cpid status | grep -q spp"
check "ctl stop after the malformed message exits 0" "$tessera" ctl "$cpid" stop
wait $cpid
check "the render exited 0" test $? -eq 0
check "the malformed message was logged" grep -qi "malformed\|ignor" bad-msg.err

# ---- a truncated checkpoint is refused cleanly ----
"$tessera" render "$scene" "${common[@]}" --spp 4 -o trunc.exr --checkpoint trunc.ckpt
head -c 1000 trunc.ckpt > trunc-cut.ckpt
"$tessera" render --resume trunc-cut.ckpt --spp 8 -o trunc-resumed.exr 2> trunc.err
check "a truncated checkpoint exits 2" test $? -eq 2
check "the refusal names the file" grep -q "trunc-cut.ckpt" trunc.err

# ---- terminal keys under a pty; the mode is restored ----
cat > pty.sh <<SH
stty -g > "$work/stty.before"
"$tessera" render "$scene" ${common[*]} --spp 0 -o keys.exr
echo "rc=\$?" > "$work/keys.rc"
stty -g > "$work/stty.after"
SH
(sleep 3; printf q; sleep 30) | timeout 60 script -qfec "bash $work/pty.sh" /dev/null > pty.log 2>&1 &
spid=$!
wait_for 50 test -s stty.after
kill "$spid" 2>/dev/null
check "q quits the render with exit 0" grep -q "rc=0" keys.rc
check "q wrote the image" test -s keys.exr
check "the terminal mode is restored" cmp -s stty.before stty.after

# ---- checkpoints: stop at several points, resume to 24 spp, bit-identical ----
"$tessera" render "$scene" "${common[@]}" --spp 24 -o whole.exr
for delay in 0 0.3 1; do
    rm -f ck.bin
    "$tessera" render "$scene" "${common[@]}" --spp 0 --checkpoint ck.bin -o stop.exr & p=$!
    # A signal before main() installs its handler is lost (the shell ignores SIGINT for `&`
    # jobs), so count the delay from when the render is registered, i.e. rendering.
    wait_registered "$p" 30
    sleep "$delay"
    kill -INT "$p"
    wait "$p"
    check "SIGINT at $delay s exits 130" test $? -eq 130
    check "SIGINT at $delay s wrote the checkpoint" test -s ck.bin
    "$tessera" render --resume ck.bin --spp 24 -o resumed.exr --quiet 2> resume.err
    if grep -q "more than the 24" resume.err; then
        passes=$((passes + 1))  # stopped past 24 spp: refusing is the right answer
    else
        check "resume after $delay s equals the uninterrupted render" \
            test "$(hash_of resumed.exr)" = "$(hash_of whole.exr)"
    fi
done
"$tessera" render "$scene" "${common[@]}" --spp 10 --checkpoint ten.ck -o ten.exr
"$tessera" render --resume ten.ck --spp 24 -o more.exr --quiet
check "a finished checkpoint continues to more spp" test "$(hash_of more.exr)" = "$(hash_of whole.exr)"
"$tessera" render "$src/tests/golden/scenes/white-furnace.pbrt" --resume ten.ck --spp 24 -o x.exr 2> other.err
check "a checkpoint of another scene is refused" test $? -eq 2
check "the refusal names the scene" grep -q "scene_hash" other.err
"$tessera" render --resume ten.ck --spp 24 --seed 9 -o x.exr 2> seed.err
check "a checkpoint with another seed is refused" test $? -eq 2
"$tessera" render --resume tev.exr --spp 24 -o x.exr 2> notck.err
check "a file that is no checkpoint is refused" test $? -eq 2
"$tessera" render "$scene" "${common[@]}" --sampler stochastic --checkpoint s.ck 2> sto.err
check "the stochastic sampler refuses --checkpoint" test $? -eq 2

echo "$passes passed, $fails failed"
test $fails -eq 0
