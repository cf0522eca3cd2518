// `tessera hash`: a 64-bit hash of an image's pixel data, equal exactly when the data are equal.
#pragma once

#include <string>

namespace tessera {

struct HashCommandOptions {
    std::string image;
    std::string window;  ///< "x0,y0,x1,y1" in image coordinates; default: the data window
};
/// Prints a 64-bit FNV-1a of the channel names and the float bits of every pixel in the window:
/// two images (or a crop and the same window of a full render) have equal hashes exactly when
/// their pixel data are equal. Exit 0, or 2 for an unreadable image / bad window.
int run_hash_command(const HashCommandOptions& options);

}  // namespace tessera
