// Live view in tev (https://github.com/Tom94/tev) over TCP: packet encoding of tev's IPC protocol
// and a client whose sender thread takes queued, coalesced window updates off the render's back.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <list>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace tessera {

/// A tev server address. Default 127.0.0.1:14158 (tev's own default).
struct TevEndpoint {
    std::string host = "127.0.0.1";
    uint16_t port = 14158;
    std::string str() const { return host + ":" + std::to_string(port); }
};

/// "HOST:PORT", "HOST", ":PORT" or "" (the default). Throws std::invalid_argument naming the text
/// for a bad port.
TevEndpoint parse_tev_endpoint(const std::string& text);

/// tev packet type bytes used here (tev's Ipc.h numbering).
inline constexpr uint8_t kTevCreateImage = 4;
inline constexpr uint8_t kTevUpdateImageV3 = 6;

/// CreateImage: [u32 LE total length incl. itself][u8 4][u8 grab_focus][name\0][i32 width]
/// [i32 height][i32 n][n × name\0]. Pure.
std::string encode_tev_create_image(const std::string& image, int width, int height,
                                    const std::vector<std::string>& channels);
/// UpdateImageV3 of rectangle (x, y, w, h) of `image` (image coordinates of the tev image):
/// [u32 length][u8 6][u8 0][name\0][i32 n][n × name\0][i32 x y w h][n × i64 offset]
/// [n × i64 stride][floats]. `interleaved` holds w·h·n floats, pixel-major (offset c, stride n).
/// Pure; throws std::invalid_argument when the size does not match.
std::string encode_tev_update_image(const std::string& image,
                                    const std::vector<std::string>& channels, int x, int y, int w,
                                    int h, const std::vector<float>& interleaved);

/// Sends an image to tev without ever blocking its callers: connect() and update() only queue
/// work for a sender thread. Updates of the same rectangle coalesce (the newest data moves to
/// the back, so overlapping rectangles still end with the newest values), which bounds the
/// queue by the number of distinct rectangles; past `max_queued` new rectangles are dropped
/// (counted). A failed connect or a lost connection prints one warning on stderr and drops
/// updates until the next connect(). Thread-safe.
class TevClient {
  public:
    TevClient(std::string image, int width, int height, std::vector<std::string> channels,
              size_t max_queued = 4096);
    /// Stops the sender thread (queued updates not yet sent are dropped; see flush()).
    ~TevClient();
    TevClient(const TevClient&) = delete;
    TevClient& operator=(const TevClient&) = delete;

    /// (Re)connects to `endpoint` (closing any current connection) and sends CreateImage; queued
    /// updates are dropped, since the caller repaints the whole image after a connect.
    void connect(const TevEndpoint& endpoint);
    /// Queues the pixels of rectangle (x, y, w, h): w·h·channels floats, pixel-major.
    void update(int x, int y, int w, int h, std::vector<float> interleaved);
    /// Waits up to `seconds` until the queue is sent (or the connection is gone). True if empty.
    bool flush(double seconds);
    /// Whether a connection is up (a snapshot).
    bool connected() const;
    /// Rectangles dropped because the queue was full.
    uint64_t dropped() const;
    const std::vector<std::string>& channels() const { return channels_; }

  private:
    using Key = std::tuple<int, int, int, int>;
    struct Item {
        Key key;
        std::vector<float> data;
    };
    void loop();
    bool open_socket(const TevEndpoint& endpoint, std::string& error);
    bool send_all(const std::string& bytes);
    void warn(const std::string& message);

    const std::string image_;
    const int width_, height_;
    const std::vector<std::string> channels_;
    const size_t max_queued_;

    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::list<Item> queue_;
    std::map<Key, std::list<Item>::iterator> index_;
    bool connect_pending_ = false;
    TevEndpoint endpoint_;
    bool up_ = false;        // a connection is open (guarded by mutex_)
    bool busy_ = false;      // the sender thread is sending an item (guarded by mutex_)
    bool connecting_ = false;  // the sender thread is connecting (guarded by mutex_)
    bool stopping_ = false;
    uint64_t dropped_ = 0;
    int fd_ = -1;            // sender thread only
    std::thread thread_;
};

}  // namespace tessera
