// Match files in hloc's layout (matches.h5 of the hierarchical localisation
// toolbox), beside features.h5 (features/hloc_feature_file.h), so that hloc's
// triangulation and reconstruction read geodesc's matches. One group per image
// pair, named as hloc's names_to_pair does: "<name0>/<name1>" with any '/' in
// a name replaced by '-'. It holds
//   matches0          N0 int32    for each keypoint of image 0, the index of its
//                                 match in image 1, or -1
//   matching_scores0  N0 float32  the match's cosine similarity (1 - d^2 / 2 of
//                                 the unit descriptors), 0 where unmatched;
//                                 hloc writes float16, and reads either
// Written whole or not at all (util/hdf5_writer.h).
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "matching/matcher.h"
#include "util/hdf5_writer.h"

namespace geodesc {

// hloc's group name for an image pair.
std::string HlocPairName(const std::string& name0, const std::string& name1);

class HlocMatchWriter {
 public:
  explicit HlocMatchWriter(const std::string& path) : file_(path) {}  // throws Error if it cannot create the file

  // Adds the matches of image pair (name0, name1); `keypoints0` is image 0's
  // keypoint count. A pair given twice, or a match index out of range, is an Error.
  void Add(const std::string& name0, const std::string& name1, size_t keypoints0, const std::vector<Match>& matches);
  // Closes the file and renames it onto its path; throws Error on failure (a full disk).
  void Commit() { file_.Commit(); }

 private:
  Hdf5Writer file_;
  std::set<std::string> pairs_;
};

}  // namespace geodesc
