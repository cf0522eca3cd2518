// tev client: little-endian packet encoding and the sender thread (blocking sockets with send
// timeouts, MSG_NOSIGNAL so a vanished tev is an error code rather than SIGPIPE).
#include "ipc/tev_client.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>
#include <stdexcept>

namespace tessera {

namespace {

void put_u32(std::string& b, uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(char(uint8_t(v >> (8 * i))));
}
void put_i64(std::string& b, int64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(char(uint8_t(uint64_t(v) >> (8 * i))));
}
void put_str(std::string& b, const std::string& s) {
    b += s;
    b.push_back('\0');
}
void set_length(std::string& b) {
    const uint32_t n = uint32_t(b.size());
    for (int i = 0; i < 4; ++i) b[size_t(i)] = char(uint8_t(n >> (8 * i)));
}

}  // namespace

TevEndpoint parse_tev_endpoint(const std::string& text) {
    TevEndpoint e;
    if (text.empty()) return e;
    const size_t colon = text.rfind(':');
    const std::string host = colon == std::string::npos ? text : text.substr(0, colon);
    if (!host.empty()) e.host = host;
    if (colon != std::string::npos) {
        const std::string port = text.substr(colon + 1);
        char* end = nullptr;
        const long p = std::strtol(port.c_str(), &end, 10);
        if (port.empty() || *end != '\0' || p < 1 || p > 65535) {
            throw std::invalid_argument("\"" + text +
                                        "\" is not HOST:PORT with a port in [1, 65535]");
        }
        e.port = uint16_t(p);
    }
    return e;
}

std::string encode_tev_create_image(const std::string& image, int width, int height,
                                    const std::vector<std::string>& channels) {
    std::string b;
    put_u32(b, 0);
    b.push_back(char(kTevCreateImage));
    b.push_back(char(0));  // grab focus: no, a live view should not steal the user's focus
    put_str(b, image);
    put_u32(b, uint32_t(width));
    put_u32(b, uint32_t(height));
    put_u32(b, uint32_t(channels.size()));
    for (const auto& c : channels) put_str(b, c);
    set_length(b);
    return b;
}

std::string encode_tev_update_image(const std::string& image,
                                    const std::vector<std::string>& channels, int x, int y, int w,
                                    int h, const std::vector<float>& interleaved) {
    const size_t n = channels.size();
    if (w < 0 || h < 0 || interleaved.size() != size_t(w) * size_t(h) * n) {
        throw std::invalid_argument("tev update: pixel data does not match the rectangle");
    }
    std::string b;
    b.reserve(64 + interleaved.size() * 4 + n * 24);
    put_u32(b, 0);
    b.push_back(char(kTevUpdateImageV3));
    b.push_back(char(0));
    put_str(b, image);
    put_u32(b, uint32_t(n));
    for (const auto& c : channels) put_str(b, c);
    put_u32(b, uint32_t(x));
    put_u32(b, uint32_t(y));
    put_u32(b, uint32_t(w));
    put_u32(b, uint32_t(h));
    for (size_t c = 0; c < n; ++c) put_i64(b, int64_t(c));
    for (size_t c = 0; c < n; ++c) put_i64(b, int64_t(n));
    for (float f : interleaved) {
        uint32_t bits;
        std::memcpy(&bits, &f, 4);
        put_u32(b, bits);
    }
    set_length(b);
    return b;
}

TevClient::TevClient(std::string image, int width, int height, std::vector<std::string> channels,
                     size_t max_queued)
    : image_(std::move(image)),
      width_(width),
      height_(height),
      channels_(std::move(channels)),
      max_queued_(max_queued) {
    thread_ = std::thread([this] { loop(); });
}

TevClient::~TevClient() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
    }
    cv_.notify_all();
    thread_.join();
    if (fd_ >= 0) ::close(fd_);
}

void TevClient::connect(const TevEndpoint& endpoint) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        connect_pending_ = true;
        endpoint_ = endpoint;
        queue_.clear();
        index_.clear();
    }
    cv_.notify_all();
}

void TevClient::update(int x, int y, int w, int h, std::vector<float> interleaved) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!up_ && !connect_pending_ && !connecting_) return;  // nobody to show it to
        const Key key{x, y, w, h};
        auto it = index_.find(key);
        if (it != index_.end()) {
            queue_.erase(it->second);
        } else if (queue_.size() >= max_queued_) {
            ++dropped_;
            return;
        }
        queue_.push_back(Item{key, std::move(interleaved)});
        index_[key] = std::prev(queue_.end());
    }
    cv_.notify_all();
}

bool TevClient::flush(double seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    cv_.wait_until(lock, until, [this] {
        return (queue_.empty() && !busy_ && !connect_pending_ && !connecting_) ||
               (!up_ && !connect_pending_ && !connecting_);
    });
    return queue_.empty() && !busy_ && !connect_pending_ && !connecting_;
}

bool TevClient::connected() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return up_;
}

uint64_t TevClient::dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
}

void TevClient::warn(const std::string& message) {
    std::cerr << ("tessera: warning: " + message + "\n") << std::flush;
}

bool TevClient::open_socket(const TevEndpoint& e, std::string& error) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(e.port);
    if (const int rc = getaddrinfo(e.host.c_str(), port.c_str(), &hints, &res); rc != 0) {
        error = gai_strerror(rc);
        return false;
    }
    for (addrinfo* p = res; p; p = p->ai_next) {
        const int fd = ::socket(p->ai_family, p->ai_socktype | SOCK_CLOEXEC, p->ai_protocol);
        if (fd < 0) continue;
        // Non-blocking connect with a deadline: an unreachable host must not hang the sender.
        fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
        int rc = ::connect(fd, p->ai_addr, p->ai_addrlen);
        if (rc < 0 && errno == EINPROGRESS) {
            pollfd pfd{fd, POLLOUT, 0};
            if (poll(&pfd, 1, 2000) == 1) {
                int err = 0;
                socklen_t len = sizeof err;
                getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
                rc = err == 0 ? 0 : -1;
                errno = err;
            } else {
                errno = ETIMEDOUT;
            }
        }
        if (rc == 0) {
            fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
            timeval tv{2, 0};  // a stalled tev turns into a lost connection, not a hang
            setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
            int one = 1;
            setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            freeaddrinfo(res);
            fd_ = fd;
            return true;
        }
        error = std::strerror(errno);
        ::close(fd);
    }
    freeaddrinfo(res);
    if (error.empty()) error = "no usable address";
    return false;
}

bool TevClient::send_all(const std::string& bytes) {
    size_t off = 0;
    while (off < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        off += size_t(n);
    }
    return true;
}

void TevClient::loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        cv_.wait(lock,
                 [this] { return stopping_ || connect_pending_ || (up_ && !queue_.empty()); });
        if (stopping_) return;
        if (connect_pending_) {
            const TevEndpoint e = endpoint_;
            connect_pending_ = false;
            up_ = false;
            connecting_ = true;
            lock.unlock();
            if (fd_ >= 0) ::close(fd_);
            fd_ = -1;
            std::string error;
            bool ok = open_socket(e, error);
            if (ok && !send_all(encode_tev_create_image(image_, width_, height_, channels_))) {
                ok = false;
                error = std::strerror(errno);
            }
            if (!ok) {
                warn("cannot connect to tev at " + e.str() + " (" + error +
                     "); rendering continues without the live view");
                if (fd_ >= 0) ::close(fd_);
                fd_ = -1;
            }
            lock.lock();
            connecting_ = false;
            if (!connect_pending_) up_ = ok;
            if (!up_) {
                queue_.clear();
                index_.clear();
            }
            cv_.notify_all();
            continue;
        }
        Item item = std::move(queue_.front());
        index_.erase(item.key);
        queue_.pop_front();
        busy_ = true;
        lock.unlock();
        const auto [x, y, w, h] = item.key;
        const bool ok = send_all(encode_tev_update_image(image_, channels_, x, y, w, h, item.data));
        if (!ok) {
            warn("lost the connection to tev (" + std::string(std::strerror(errno)) +
                 "); rendering continues without the live view");
            ::close(fd_);
            fd_ = -1;
        }
        lock.lock();
        busy_ = false;
        if (!ok && !connect_pending_) {
            up_ = false;
            queue_.clear();
            index_.clear();
        }
        cv_.notify_all();
    }
}

}  // namespace tessera
