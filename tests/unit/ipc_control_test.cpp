// Control channel pieces without a running render: tev packet layouts decoded by hand, endpoint
// parsing, control message round trips and malformed bodies, the per-user queue's privacy and
// stale-message purge, registry entries, and the tev client against a loopback listener.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/ipc.h>
#include <sys/msg.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "ipc/control_queue.h"
#include "ipc/render_registry.h"
#include "ipc/tev_client.h"

namespace tessera {
namespace {

uint32_t u32_at(const std::string& b, size_t o) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(b[o + size_t(i)]);
    return v;
}

TEST(IpcTev, CreateImageLayout) {
    const std::string p = encode_tev_create_image("img", 5, 3, {"R", "G"});
    // 4 length + 1 type + 1 focus + "img\0" + 3 × i32 + "R\0" + "G\0"
    ASSERT_EQ(p.size(), size_t(4 + 1 + 1 + 4 + 12 + 2 + 2));
    EXPECT_EQ(u32_at(p, 0), p.size());
    EXPECT_EQ(uint8_t(p[4]), 4);
    EXPECT_EQ(p[5], 0);
    EXPECT_EQ(p.substr(6, 4), std::string("img\0", 4));
    EXPECT_EQ(u32_at(p, 10), 5u);
    EXPECT_EQ(u32_at(p, 14), 3u);
    EXPECT_EQ(u32_at(p, 18), 2u);
    EXPECT_EQ(p.substr(22), std::string("R\0G\0", 4));
}

TEST(IpcTev, UpdateImageV3Layout) {
    const std::vector<float> px = {1.5f, -2.0f, 0.25f, 8.0f};  // 2 pixels × 2 channels
    const std::string p = encode_tev_update_image("i", {"R", "G"}, 7, 9, 2, 1, px);
    size_t o = 0;
    EXPECT_EQ(u32_at(p, o), p.size());
    EXPECT_EQ(uint8_t(p[4]), 6);
    o = 6;
    EXPECT_EQ(p.substr(o, 2), std::string("i\0", 2));
    o += 2;
    EXPECT_EQ(u32_at(p, o), 2u);
    o += 4;
    EXPECT_EQ(p.substr(o, 4), std::string("R\0G\0", 4));
    o += 4;
    EXPECT_EQ(u32_at(p, o), 7u);
    EXPECT_EQ(u32_at(p, o + 4), 9u);
    EXPECT_EQ(u32_at(p, o + 8), 2u);
    EXPECT_EQ(u32_at(p, o + 12), 1u);
    o += 16;
    EXPECT_EQ(u32_at(p, o), 0u);       // offset of R
    EXPECT_EQ(u32_at(p, o + 8), 1u);   // offset of G
    EXPECT_EQ(u32_at(p, o + 16), 2u);  // stride of R
    EXPECT_EQ(u32_at(p, o + 24), 2u);  // stride of G
    o += 32;
    ASSERT_EQ(p.size() - o, 16u);
    float f;
    const uint32_t bits = u32_at(p, o + 12);
    std::memcpy(&f, &bits, 4);
    EXPECT_EQ(f, 8.0f);
}

TEST(IpcTev, UpdateImageRejectsWrongSize) {
    EXPECT_THROW(encode_tev_update_image("i", {"R"}, 0, 0, 2, 2, {1.0f}), std::invalid_argument);
}

TEST(IpcTev, EndpointParsing) {
    EXPECT_EQ(parse_tev_endpoint("").str(), "127.0.0.1:14158");
    EXPECT_EQ(parse_tev_endpoint("localhost:9000").str(), "localhost:9000");
    EXPECT_EQ(parse_tev_endpoint(":77").str(), "127.0.0.1:77");
    EXPECT_EQ(parse_tev_endpoint("host").str(), "host:14158");
    EXPECT_THROW(parse_tev_endpoint("h:0"), std::invalid_argument);
    EXPECT_THROW(parse_tev_endpoint("h:70000"), std::invalid_argument);
    EXPECT_THROW(parse_tev_endpoint("h:x"), std::invalid_argument);
}

TEST(IpcTev, ClientSendsCreateThenCoalescedUpdates) {
    const int srv = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(bind(srv, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(listen(srv, 1), 0);
    socklen_t len = sizeof a;
    getsockname(srv, reinterpret_cast<sockaddr*>(&a), &len);
    std::string got;
    {
        TevClient client("t", 4, 4, {"R"});
        TevEndpoint e;
        e.port = ntohs(a.sin_port);
        client.connect(e);
        client.update(0, 0, 1, 1, {1.0f});
        client.update(0, 0, 1, 1, {2.0f});  // may coalesce with the first
        ASSERT_TRUE(client.flush(5.0));
        EXPECT_TRUE(client.connected());
    }
    const int c = accept(srv, nullptr, nullptr);
    ASSERT_GE(c, 0);
    char buf[4096];
    ssize_t n;
    while ((n = read(c, buf, sizeof buf)) > 0) got.append(buf, size_t(n));
    close(c);
    close(srv);
    const std::string create = encode_tev_create_image("t", 4, 4, {"R"});
    ASSERT_GE(got.size(), create.size());
    EXPECT_EQ(got.substr(0, create.size()), create);
    const std::string last = encode_tev_update_image("t", {"R"}, 0, 0, 1, 1, {2.0f});
    ASSERT_GE(got.size(), create.size() + last.size());
    EXPECT_EQ(got.substr(got.size() - last.size()), last) << "the newest value arrives last";
}

TEST(IpcTev, ClientWithoutServerWarnsAndDropsUpdates) {
    TevClient client("t", 2, 2, {"R"});
    TevEndpoint e;
    e.port = 1;  // nothing listens on port 1 of loopback
    client.connect(e);
    client.flush(5.0);
    EXPECT_FALSE(client.connected());
    client.update(0, 0, 1, 1, {1.0f});  // ignored, not queued forever
    EXPECT_TRUE(client.flush(0.1));
}

TEST(IpcControl, MessageRoundTrip) {
    ControlMessage m;
    m.to_start = 42;
    m.from_pid = 7;
    m.from_start = 99;
    m.seq = 123456789;
    m.command = "save";
    m.argument = "/tmp/a b\nc.exr";  // spaces and newlines survive
    const auto d = decode_control_message(encode_control_message(m), 5);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->to_pid, 5);
    EXPECT_EQ(d->to_start, 42u);
    EXPECT_EQ(d->from_pid, 7);
    EXPECT_EQ(d->from_start, 99u);
    EXPECT_EQ(d->seq, 123456789u);
    EXPECT_FALSE(d->reply);
    EXPECT_EQ(d->command, "save");
    EXPECT_EQ(d->argument, m.argument);
}

TEST(IpcControl, MalformedMessagesAreRejected) {
    EXPECT_FALSE(decode_control_message("", 1));
    EXPECT_FALSE(decode_control_message("garbage", 1));
    EXPECT_FALSE(decode_control_message("TSC1 Q 1 2 3 4 1\n", 1));        // no command line
    EXPECT_FALSE(decode_control_message("TSC2 Q 1 2 3 4 1\nstop\n", 1));  // wrong magic
    EXPECT_FALSE(decode_control_message("TSC1 X 1 2 3 4 1\nstop\n", 1));  // wrong kind
    EXPECT_FALSE(decode_control_message("TSC1 Q 1 0 3 4 1\nstop\n", 1));  // no sender
    EXPECT_FALSE(decode_control_message("TSC1 Q 1 2 3 4 1 9\nstop\n", 1));
    EXPECT_TRUE(decode_control_message("TSC1 Q 1 2 3 4 1\nstop\n", 1));
}

TEST(IpcControl, ProcessStartTimeIdentifiesLiveProcesses) {
    EXPECT_GT(process_start_time(getpid()), 0u);
    EXPECT_EQ(process_start_time(getpid()), process_start_time(getpid()));
    EXPECT_EQ(process_start_time(0x7ffffff0), 0u);
}

TEST(IpcControl, QueueIsPrivateAndPurgesStaleMessages) {
    ControlQueue q;
    msqid_ds ds{};
    ASSERT_EQ(msgctl(q.id(), IPC_STAT, &ds), 0);
    EXPECT_EQ(ds.msg_perm.mode & 0777, 0600u);
    EXPECT_EQ(ds.msg_perm.uid, getuid());
    // Address a PID no process has, so the test cannot disturb a real render.
    const pid_t ghost = 0x7ffffff1;
    ControlMessage m;
    m.to_pid = ghost;
    m.from_pid = getpid();
    m.command = "stop";
    m.to_start = 1;  // an earlier process
    ASSERT_TRUE(q.send(m));
    m.to_start = 2;  // the current one
    m.command = "status";
    ASSERT_TRUE(q.send(m));
    EXPECT_EQ(q.purge_stale(ghost, 2), 1);
    const auto kept = q.receive(ghost);
    ASSERT_TRUE(kept.has_value());
    EXPECT_EQ(kept->command, "status");
    EXPECT_FALSE(q.receive(ghost).has_value());
}

TEST(IpcRegistry, EntryRoundTrip) {
    RenderEntry e;
    e.pid = 123;
    e.start_time = 456;
    e.scene = "/a/b c.pbrt";
    e.output = "o.exr";
    e.spp_done = 17;
    e.spp_target = 64;
    e.samples_per_second = 1234.5;
    e.eta_seconds = 9.25;
    const RenderEntry d = parse_entry(format_entry(e));
    EXPECT_EQ(d.pid, 123);
    EXPECT_EQ(d.start_time, 456u);
    EXPECT_EQ(d.scene, "/a/b c.pbrt");
    EXPECT_EQ(d.spp_done, 17u);
    EXPECT_EQ(d.spp_target, 64u);
    EXPECT_DOUBLE_EQ(d.samples_per_second, 1234.5);
    EXPECT_DOUBLE_EQ(d.eta_seconds, 9.25);
}

TEST(IpcRegistry, ListKeepsLiveEntriesAndSweepsStaleOnes) {
    char tmpl[] = "/tmp/tessera-registry-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    setenv("TESSERA_RUNTIME_DIR", tmpl, 1);
    RenderEntry live;
    live.pid = getpid();
    live.start_time = process_start_time(getpid());
    ASSERT_TRUE(write_entry(live));
    RenderEntry stale = live;
    stale.pid = 0x7ffffff2;  // no such process
    ASSERT_TRUE(write_entry(stale));
    RenderEntry reused = live;
    reused.start_time += 1;  // our PID, but another process's start time
    reused.pid = getpid();
    const auto first = list_entries();
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(first[0].pid, getpid());
    ASSERT_TRUE(write_entry(reused));
    EXPECT_TRUE(list_entries().empty()) << "a reused PID is not the registered render";
    remove_entry(getpid());
    unsetenv("TESSERA_RUNTIME_DIR");
    rmdir(tmpl);
}

TEST(IpcControl, RepliesHaveTheirOwnQueueAndDeadAddresseesAreSwept) {
    ControlQueue q;
    EXPECT_NE(q.id(), q.reply_id());
    // Requests to a PID no process has fill the request queue (what a flood at a render that
    // exited leaves); a reply still finds room, and sweep_dead empties the garbage.
    const pid_t ghost = 0x7ffffff2;
    ControlMessage m;
    m.to_pid = ghost;
    m.to_start = 1;
    m.from_pid = getpid();
    m.from_start = process_start_time(getpid());
    m.command = "status";
    int sent = 0;
    while (sent < 100000 && q.send(m)) ++sent;
    ASSERT_GT(sent, 0);
    ASSERT_LT(sent, 100000) << "the request queue never filled";
    ControlMessage r = m;
    r.reply = true;
    r.to_pid = getpid();  // alive: the sweep keeps it
    r.to_start = m.from_start;
    r.argument = "a reply";
    EXPECT_TRUE(q.send(r));
    EXPECT_GE(q.sweep_dead(), sent);
    EXPECT_TRUE(q.send(m));  // room again
    EXPECT_EQ(q.purge_stale(ghost, 0), 1);
    const auto got = q.receive(getpid());
    ASSERT_TRUE(got.has_value());
    EXPECT_TRUE(got->reply);
    EXPECT_EQ(got->argument, "a reply");
}

}  // namespace
}  // namespace tessera
