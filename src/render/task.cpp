// Names of the task kinds, for logs, stats and error messages.
#include "render/task.h"

namespace tessera {

const char* to_string(TaskType type) {
    switch (type) {
        case TaskType::kRender:
            return "render";
        case TaskType::kMerge:
            return "merge";
        case TaskType::kWriteSnapshot:
            return "snapshot";
        case TaskType::kWritePreview:
            return "preview";
        case TaskType::kWriteExit:
            return "write-exit";
        case TaskType::kTevConnect:
            return "tev";
        case TaskType::kPoison:
            return "poison";
    }
    return "unknown";
}

}  // namespace tessera
