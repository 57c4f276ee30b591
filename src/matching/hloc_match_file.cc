#include "matching/hloc_match_file.h"

#include <algorithm>

#include "util/error.h"

namespace geodesc {

std::string HlocPairName(const std::string& name0, const std::string& name1) {
  auto flat = [](std::string s) {
    std::replace(s.begin(), s.end(), '/', '-');
    return s;
  };
  return flat(name0) + "/" + flat(name1);
}

void HlocMatchWriter::Add(const std::string& name0, const std::string& name1, size_t keypoints0,
                          const std::vector<Match>& matches) {
  const std::string& path = file_.path();
  Check(!name0.empty() && !name1.empty(), path + ": empty image name");
  const std::string group = HlocPairName(name0, name1);
  Check(pairs_.insert(group).second, path + ": pair " + name0 + " " + name1 + " given twice");
  std::vector<int32_t> index(keypoints0, -1);
  std::vector<float> score(keypoints0, 0.0f);
  for (const Match& m : matches) {
    Check(m.a < keypoints0, path + " (" + group + "): match of keypoint " + std::to_string(m.a) + " of " +
                                std::to_string(keypoints0));
    index[m.a] = static_cast<int32_t>(m.b);
    score[m.a] = 1.0f - 0.5f * m.distance * m.distance;
  }
  using T = Hdf5Dataset::Type;
  const uint64_t n = keypoints0;
  file_.WriteGroup(group, {{"matches0", {n}, T::kInt32, index.data()},
                           {"matching_scores0", {n}, T::kFloat32, score.data()}});
}

}  // namespace geodesc
