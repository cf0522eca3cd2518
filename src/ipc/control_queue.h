// `tessera ctl` transport (thesis: ART's impresario): two System V message queues per user
// (requests, replies), mode 0600, message type = the addressee's PID, every message stamped with
// the addressee's process start time so a later process reusing the PID never acts on it. No
// call ever blocks.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>

namespace tessera {

/// Start time of process `pid` (clock ticks since boot, /proc/PID/stat field 22), or 0 if the
/// process does not exist. Together with the PID it names one process for good.
uint64_t process_start_time(pid_t pid);

/// A decoded control message. Requests: to = target, from = sender (replies go to from_pid
/// stamped with from_start); replies: the same layout with `ok` and `text`.
struct ControlMessage {
    pid_t to_pid = 0;
    uint64_t to_start = 0;
    pid_t from_pid = 0;
    uint64_t from_start = 0;
    uint64_t seq = 0;        ///< a reply carries its request's seq
    bool reply = false;
    bool ok = true;          ///< replies only
    std::string command;     ///< requests: status, save, preview, tev, stop
    std::string argument;    ///< requests: optional path or HOST:PORT; replies: the text
};

/// Text form carried in the message body: "TSC1 Q|R to_start from_pid from_start seq ok\n
/// command\nargument". decode returns nullopt for anything malformed (never throws).
std::string encode_control_message(const ControlMessage& m);
std::optional<ControlMessage> decode_control_message(const std::string& body, pid_t to_pid);

/// The message queues of the current user: requests on one, replies on a second, so a flood of
/// requests that fills the first never leaves a render without room for its replies. Thread-safe
/// (System V calls are atomic).
class ControlQueue {
  public:
    /// Largest body in bytes (paths included).
    static constexpr size_t kMaxBody = 4096;

    /// Opens (creating if needed) the two queues keyed by the user's uid, mode 0600. Refuses
    /// (std::runtime_error with the reason) a queue under those keys owned by another user or
    /// readable/writable by others, so nobody else can stop your render.
    ControlQueue();
    /// The request queue's key for uid (exposed for tests and the error messages).
    static int key_for(uid_t uid);
    /// The reply queue's key for uid.
    static int reply_key_for(uid_t uid);

    /// Sends without blocking (a reply on the reply queue, a request on the request queue);
    /// false if that queue is full or gone (errno kept).
    bool send(const ControlMessage& m);
    /// Takes the next message addressed to `pid` (requests first, then replies), without
    /// blocking. Malformed bodies are returned as a message with command "" and argument = the
    /// reason.
    std::optional<ControlMessage> receive(pid_t pid);
    /// Removes every message addressed to `pid` whose to_start differs from `start` (stale:
    /// meant for an earlier process with the same PID); returns how many.
    int purge_stale(pid_t pid, uint64_t start);

    /// Drops, from both queues, every message whose addressee has exited (no process with its
    /// PID and start time), keeping the others in order; returns how many were dropped. Without
    /// it, requests left for a render that exited mid-flood would fill the queue for good.
    int sweep_dead();

    int id() const { return id_; }
    int reply_id() const { return reply_id_; }

  private:
    int id_ = -1;
    int reply_id_ = -1;
};

}  // namespace tessera
