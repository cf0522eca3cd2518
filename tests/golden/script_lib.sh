# Helpers the CLI-level test scripts share; source it after setting $tessera, passes and fails.
# check NAME COMMAND...: counts a pass, or prints FAILED: NAME and counts a failure.
check() {
    local name=$1; shift
    if "$@"; then passes=$((passes + 1)); else echo "FAILED: $name"; fails=$((fails + 1)); fi
}
hash_of() { "$tessera" hash "$@"; }
# wait_for SECONDS COMMAND...: polls until the command succeeds; 1 when it never does.
wait_for() {
    local until=$((SECONDS + $1)); shift
    while ! "$@" 2>/dev/null; do
        [ $SECONDS -ge $until ] && return 1
        sleep 0.1
    done
}
# wait_registered PID [SECONDS (60)]: waits until render PID is in `tessera ctl list`; its signal
# handler is installed by then. A signal sent earlier meets the SIG_IGN a non-interactive shell
# gives background jobs, and is lost.
is_registered() { "$tessera" ctl list | grep -q "^ *$1 "; }
wait_registered() {
    wait_for "${2:-60}" is_registered "$1" || { echo "render $1 never registered"; return 1; }
}
