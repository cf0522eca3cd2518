// System V control queue: key from the uid, owner and mode checked on open, IPC_NOWAIT everywhere
// (a full queue drops the message rather than stalling a render), text bodies.
#include "ipc/control_queue.h"

#include <sys/ipc.h>
#include <sys/msg.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <limits>
#include <map>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace tessera {

namespace {

struct RawMessage {
    long mtype;
    char body[ControlQueue::kMaxBody];
};

}  // namespace

uint64_t process_start_time(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (!std::getline(in, line)) return 0;
    // The command name (field 2) may hold spaces and parentheses: count fields after the last ')'.
    const size_t close = line.rfind(')');
    if (close == std::string::npos) return 0;
    std::istringstream rest(line.substr(close + 1));
    std::string field;
    for (int i = 3; i <= 22; ++i) {
        if (!(rest >> field)) return 0;
    }
    try {
        return std::stoull(field);
    } catch (const std::exception&) {
        return 0;
    }
}

std::string encode_control_message(const ControlMessage& m) {
    std::ostringstream s;
    s << "TSC1 " << (m.reply ? 'R' : 'Q') << ' ' << m.to_start << ' ' << m.from_pid << ' '
      << m.from_start << ' ' << m.seq << ' ' << (m.ok ? 1 : 0) << '\n'
      << m.command << '\n'
      << m.argument;
    return s.str();
}

std::optional<ControlMessage> decode_control_message(const std::string& body, pid_t to_pid) {
    const size_t nl1 = body.find('\n');
    if (nl1 == std::string::npos) return std::nullopt;
    const size_t nl2 = body.find('\n', nl1 + 1);
    if (nl2 == std::string::npos) return std::nullopt;
    // Exactly seven space-separated fields; every number all digits and in range (stream
    // extraction would stop inside "4-0" and read the rest as the next field).
    std::istringstream head(body.substr(0, nl1));
    std::string f[8];
    int nf = 0;
    while (nf < 8 && head >> f[nf]) ++nf;
    if (nf != 7 || f[0] != "TSC1" || (f[1] != "Q" && f[1] != "R")) return std::nullopt;
    auto number = [](const std::string& t, uint64_t& v) {
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        return ec == std::errc() && end == t.data() + t.size();
    };
    ControlMessage m;
    uint64_t from_pid = 0, ok = 0;
    if (!number(f[2], m.to_start) || !number(f[3], from_pid) || !number(f[4], m.from_start) ||
        !number(f[5], m.seq) || !number(f[6], ok))
        return std::nullopt;
    const std::string kind = f[1];
    if (from_pid == 0 || from_pid > uint64_t(std::numeric_limits<pid_t>::max()) || ok > 1)
        return std::nullopt;
    m.to_pid = to_pid;
    m.from_pid = pid_t(from_pid);
    m.reply = kind == "R";
    m.ok = ok == 1;
    m.command = body.substr(nl1 + 1, nl2 - nl1 - 1);
    m.argument = body.substr(nl2 + 1);
    return m;
}

int ControlQueue::key_for(uid_t uid) {
    // 'T' in the high byte keeps clear of keys other programs derive from small integers; a
    // collision between two uids is caught by the owner check in the constructor.
    return int(0x54000000u | ((uint32_t(uid) * 2654435761u) >> 8 & 0xffffffu));
}

int ControlQueue::reply_key_for(uid_t uid) {
    return int(0x55000000u | (uint32_t(key_for(uid)) & 0xffffffu));  // 'U': the reply queue
}

namespace {

/// Opens (creating) the queue under `key` and checks it is this user's alone.
int open_private_queue(key_t key, uid_t uid) {
    const int id = msgget(key, IPC_CREAT | 0600);
    if (id < 0) {
        throw std::runtime_error("cannot open the control message queue (key " +
                                 std::to_string(key) + "): " + std::strerror(errno));
    }
    msqid_ds ds{};
    if (msgctl(id, IPC_STAT, &ds) != 0) {
        throw std::runtime_error(std::string("cannot inspect the control message queue: ") +
                                 std::strerror(errno));
    }
    if (ds.msg_perm.uid != uid || ds.msg_perm.cuid != uid || (ds.msg_perm.mode & 0077) != 0) {
        throw std::runtime_error("the control message queue " + std::to_string(id) +
                                 " (key " + std::to_string(key) +
                                 ") is not private to this user (owner or mode 0600 wrong); "
                                 "refusing to use it");
    }
    return id;
}

}  // namespace

ControlQueue::ControlQueue() {
    const uid_t uid = getuid();
    id_ = open_private_queue(key_t(key_for(uid)), uid);
    try {
        reply_id_ = open_private_queue(key_t(reply_key_for(uid)), uid);
    } catch (...) {
        id_ = -1;
        throw;
    }
}

bool ControlQueue::send(const ControlMessage& m) {
    const std::string body = encode_control_message(m);
    if (body.size() > kMaxBody || m.to_pid <= 0) {
        errno = EMSGSIZE;
        return false;
    }
    RawMessage raw{};
    raw.mtype = long(m.to_pid);
    std::memcpy(raw.body, body.data(), body.size());
    return msgsnd(m.reply ? reply_id_ : id_, &raw, body.size(), IPC_NOWAIT) == 0;
}

std::optional<ControlMessage> ControlQueue::receive(pid_t pid) {
    RawMessage raw{};
    for (int q = 0;;) {
        const int id = q == 0 ? id_ : reply_id_;
        const ssize_t n = msgrcv(id, &raw, sizeof raw.body, long(pid), IPC_NOWAIT | MSG_NOERROR);
        if (n < 0) {
            if (errno == EINTR) continue;
            if (++q < 2) continue;  // nothing on the request queue: try the reply queue
            return std::nullopt;
        }
        const std::string body(raw.body, size_t(n));
        if (auto m = decode_control_message(body, pid)) return m;
        ControlMessage bad;
        bad.to_pid = pid;
        bad.argument = "malformed control message of " + std::to_string(n) + " bytes";
        return bad;
    }
}

int ControlQueue::sweep_dead() {
#ifndef MSG_COPY
#define MSG_COPY 040000  // Linux: msgrcv copies the message at index msgtyp, leaving it queued
#endif
    int dropped = 0;
    for (const int id : {id_, reply_id_}) {
        msqid_ds ds{};
        if (msgctl(id, IPC_STAT, &ds) != 0) continue;
        // Peek at every message (MSG_COPY leaves them queued, in order): an addressee is dead
        // when no process has its PID, or every message to it names another start time.
        std::map<pid_t, bool> dead;  // addressee -> every message to it is for a dead process
        RawMessage raw{};
        for (msglen_t i = 0; i < ds.msg_qnum; ++i) {
            const ssize_t n =
                msgrcv(id, &raw, sizeof raw.body, long(i), IPC_NOWAIT | MSG_COPY | MSG_NOERROR);
            if (n < 0) break;  // no MSG_COPY in this kernel, or the queue shrank meanwhile
            const pid_t to = pid_t(raw.mtype);
            const auto m = decode_control_message(std::string(raw.body, size_t(n)), to);
            const uint64_t start = process_start_time(to);
            const bool gone = start == 0 || (m && m->to_start != start);
            auto [it, fresh] = dead.emplace(to, gone);
            if (!fresh) it->second = it->second && gone;
        }
        for (const auto& [to, gone] : dead) {
            if (!gone) continue;
            while (msgrcv(id, &raw, sizeof raw.body, long(to), IPC_NOWAIT | MSG_NOERROR) >= 0)
                ++dropped;
        }
    }
    return dropped;
}

int ControlQueue::purge_stale(pid_t pid, uint64_t start) {
    int purged = 0;
    std::vector<ControlMessage> keep;
    while (auto m = receive(pid)) {
        if (!m->command.empty() && m->to_start == start) {
            keep.push_back(*m);
        } else {
            ++purged;
        }
    }
    for (const auto& m : keep) send(m);
    return purged;
}

}  // namespace tessera
