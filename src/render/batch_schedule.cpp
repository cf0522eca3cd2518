// Batch schedule: every window of an epoch gets the same batch, so all windows hold the same
// sample count at epoch boundaries and the final cut is simply "total − scheduled".
#include "render/batch_schedule.h"

#include <algorithm>

namespace tessera {

BatchSchedule::BatchSchedule(int windows, uint64_t total_per_window, bool unlimited)
    : windows_(std::max(0, windows)),
      total_(unlimited ? 0 : total_per_window),
      unlimited_(unlimited) {}

bool BatchSchedule::finished() const {
    if (stopped_ || windows_ == 0) return true;
    if (unlimited_) return false;
    // Finished when the current epoch has been fully handed out and it reached the total.
    const bool epoch_done = epoch_ < 0 || next_window_ >= windows_;
    const uint64_t after = epoch_ < 0 ? 0 : epoch_start_ + epoch_batch_;
    return epoch_done && after >= total_;
}

std::optional<BatchItem> BatchSchedule::next() {
    if (finished()) return std::nullopt;
    if (epoch_ < 0 || next_window_ >= windows_) {
        if (epoch_ >= 0) {
            epoch_start_ += epoch_batch_;
            // Doubling only between epochs keeps sample counts uniform over the image.
            if (grow_) batch_ = std::min(batch_ * 2, kMaxBatch);
        }
        grow_ = false;
        ++epoch_;
        next_window_ = 0;
        epoch_batch_ = unlimited_ ? batch_ : std::min(batch_, total_ - epoch_start_);
        largest_ = std::max(largest_, epoch_batch_);
    }
    BatchItem item{next_window_, epoch_, epoch_start_, epoch_batch_};
    ++next_window_;
    return item;
}

void BatchSchedule::note_swap(size_t inactive_size) {
    if (inactive_size > kGrowthThreshold) {
        grow_ = true;
        ++growth_signals_;
    }
}

uint64_t BatchSchedule::scheduled(int w) const {
    if (epoch_ < 0 || w < 0 || w >= windows_) return 0;
    return epoch_start_ + (w < next_window_ ? epoch_batch_ : 0);
}

}  // namespace tessera
