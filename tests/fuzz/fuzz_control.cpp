// Fuzz harness: control-message bodies through decode_control_message; whatever decodes must
// come back unchanged from encode → decode, with a PID the sender could have.
#include <sstream>
#include <string>

#include "fuzz_harnesses.h"
#include "ipc/control_queue.h"

namespace tessera::fuzz {

int fuzz_control(const uint8_t* data, size_t size) {
    const std::string body(reinterpret_cast<const char*>(data), size);
    const std::optional<ControlMessage> m = decode_control_message(body, 4242);
    if (!m) return 0;
    if (m->from_pid <= 0) fail("control: decoded a non-positive sender PID");
    if (m->to_pid != 4242) fail("control: to_pid not the receiver's");
    if (m->command.find('\n') != std::string::npos) fail("control: newline in the command");
    const std::optional<ControlMessage> r = decode_control_message(encode_control_message(*m), 4242);
    if (!r) fail("control: a decoded message does not decode after encoding");
    if (r->to_start != m->to_start || r->from_pid != m->from_pid ||
        r->from_start != m->from_start || r->seq != m->seq || r->reply != m->reply ||
        r->ok != m->ok || r->command != m->command || r->argument != m->argument)
        fail("control: encode → decode changed the message");
    // The numbers read must be those written: each field of the re-encoded head equals the
    // body's (unless the body spelled it with a sign or leading zeros), so nothing wrapped or
    // was truncated on the way in.
    std::istringstream a(body.substr(0, body.find('\n')));
    std::istringstream b(encode_control_message(*m));
    std::string ta, tb;
    for (int i = 0; i < 7 && (a >> ta) && (b >> tb); ++i) {
        const bool plain = ta[0] != '+' && ta[0] != '-' && !(ta[0] == '0' && ta.size() > 1);
        if (plain && ta != tb)
            fail("control: field " + std::to_string(i) + " '" + ta + "' decoded as '" + tb + "'");
    }
    return 0;
}

}  // namespace tessera::fuzz
