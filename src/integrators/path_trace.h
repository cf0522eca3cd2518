// A human-readable log of one sample's path for --debug-sample. The integrators write to it
// only when it is non-null, so normal renders pay one branch per event.
#pragma once

#include <string>
#include <vector>

#include <fmt/format.h>

namespace tessera {

class PathTrace {
public:
    template <typename... Args>
    void log(fmt::format_string<Args...> f, Args&&... args) {
        lines_.push_back(std::string(indent_, ' ') + fmt::format(f, std::forward<Args>(args)...));
    }
    void push() { indent_ += 2; }
    void pop() { indent_ = indent_ >= 2 ? indent_ - 2 : 0; }
    const std::vector<std::string>& lines() const { return lines_; }

private:
    std::vector<std::string> lines_;
    int indent_ = 0;
};

#define TESSERA_TRACE(trace, ...) \
    do {                          \
        if (trace) (trace)->log(__VA_ARGS__); \
    } while (0)

}  // namespace tessera
