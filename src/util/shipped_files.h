// Where the files the project ships (models/: the descriptor, the frame
// networks) are found at run time: the installed package's share/geodesc/
// beside the running binary, else the source tree of a build-tree binary.
#pragma once

#include <string>
#include <vector>

namespace geodesc {

// `relative` (e.g. "models/geodesc.gdm") in the installed share/geodesc/, then
// in the source tree (build-tree binaries only), in that order.
std::vector<std::string> ShippedFileCandidates(const std::string& relative);
// The first candidate that is a regular file, else "".
std::string FindShippedFile(const std::string& relative);

}  // namespace geodesc
