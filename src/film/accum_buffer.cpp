// Exact fixed-point pixel buffers: allocation, clearing and the order-independent merge of a
// tile into the master film.
#include "film/accum_buffer.h"

#include <algorithm>
#include <stdexcept>

namespace tessera {

IntRect IntRect::intersect(const IntRect& o) const {
    IntRect r{std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
    // Normalise an empty result so width()/height() are never negative.
    if (r.x1 < r.x0) r.x1 = r.x0;
    if (r.y1 < r.y0) r.y1 = r.y0;
    return r;
}

void AccumBuffer::reset(const IntRect& rect, int channels) {
    if (rect.width() < 0 || rect.height() < 0 || channels < 0)
        throw std::invalid_argument("AccumBuffer::reset: negative size");
    rect_ = rect;
    channels_ = channels;
    data_.assign(size_t(rect.width()) * size_t(rect.height()) * size_t(channels), 0);
    overflows_ = 0;
}

void AccumBuffer::clear() {
    std::fill(data_.begin(), data_.end(), 0);
    overflows_ = 0;
}

void AccumBuffer::merge_into(AccumBuffer& dst) const {
    if (dst.channels_ != channels_)
        throw std::invalid_argument("AccumBuffer::merge_into: channel counts differ");
    // Overflows this buffer counted while converting splats travel with its sums, so the film's
    // count is the total whatever the tiling.
    dst.overflows_ += overflows_;
    const IntRect r = rect_.intersect(dst.rect_);
    if (r.empty()) return;
    const size_t n = size_t(r.width()) * size_t(channels_);
    for (int y = r.y0; y < r.y1; ++y) {
        const int64_t* s = pixel(r.x0, y);
        int64_t* d = dst.pixel(r.x0, y);
        for (size_t k = 0; k < n; ++k) fixed_add(d[k], s[k], dst.overflows_);
    }
}

}  // namespace tessera
