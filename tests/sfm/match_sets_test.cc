#include "sfm/match_sets.h"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_scene.h"
#include "util/error.h"

namespace geodesc {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

Eigen::Vector3d CameraCentreAt(double deg) {
  return 10 * Eigen::Vector3d(std::sin(deg * kDegree), 0.0, std::cos(deg * kDegree));
}
double G(double a, double s) { return std::exp(-a * a / (2 * s * s)); }

// Three cameras around the z axis (0, +30 and -5 degrees) looking at points
// at the origin, with tracks chosen to exercise every rule.
struct Fixture {
  SceneGeometry scene;
  std::vector<bool> keep;
  std::vector<Eigen::Vector3d> normals;

  Fixture() {
    for (double a : {0.0, 30.0, -5.0}) {
      scene.cameras.push_back(testing::LookAtCamera(CameraCentreAt(a), {0, 0, 0}));
    }
    const Eigen::Vector3d z(0, 0, 1), tilted(0, std::sin(20 * kDegree), std::cos(20 * kDegree));
    Add({0, 1, 2}, z, true);  // p0
    Add({1, 0}, z, true);     // p1: track not in image order
    Add({1, 2, 1}, z, true);  // p2: twice in image 1 -> only image 2 usable -> unused
    Add({0, 2}, z, false);    // p3: discarded by the mask
    Add({0, 2}, Eigen::Vector3d::Zero(), true);  // p4: no normal
    Add({0, 2}, tilted, true);                   // p5
    Add({0}, z, true);                           // p6: one image only
  }
  void Add(const std::vector<int>& images, const Eigen::Vector3d& n, bool kept) {
    ScenePoint p;
    const int index = static_cast<int>(scene.points.size());
    for (int im : images) p.track.push_back({im, 10 * index + im, {500, 400}});
    scene.points.push_back(p);
    normals.push_back(n);
    keep.push_back(kept);
  }
};

TEST(MatchSets, HandCheckedScene) {
  const Fixture f;
  const MatchSets m = BuildMatchSets(f.scene, f.keep, f.normals);
  ASSERT_EQ(m.pairs.size(), 3u);

  // (0, 1): p0 and p1, both 30 degrees apart with incidences 0 and 30.
  const ImagePairMatchSet& a = m.pairs[0];
  EXPECT_EQ(a.image_i, 0);
  EXPECT_EQ(a.image_j, 1);
  ASSERT_EQ(a.matches.size(), 2u);
  EXPECT_EQ(a.matches[0].point, 0);
  EXPECT_EQ(a.matches[0].track_i, 0);
  EXPECT_EQ(a.matches[0].track_j, 1);
  EXPECT_EQ(a.matches[1].point, 1);
  EXPECT_EQ(a.matches[1].track_i, 1);  // image 0 is the second observation of p1
  EXPECT_EQ(a.matches[1].track_j, 0);
  EXPECT_EQ(a.matches[1].keypoint_i, 10);
  EXPECT_EQ(a.matches[1].keypoint_j, 11);
  const double s01 = G(30, 15) * G(30, 20);
  EXPECT_NEAR(a.matches[0].s_patch, s01, 1e-12);
  EXPECT_NEAR(a.matches[1].s_patch, s01, 1e-12);
  EXPECT_NEAR(a.image_similarity, s01, 1e-12);
  EXPECT_FALSE(a.too_similar);

  // (0, 2): p0 (5 degrees apart, incidences 0 and 5) and p5 (normal tilted
  // 20 degrees about x: incidences 20 and acos(cos 5 cos 20)).
  const ImagePairMatchSet& b = m.pairs[1];
  EXPECT_EQ(b.image_i, 0);
  EXPECT_EQ(b.image_j, 2);
  ASSERT_EQ(b.matches.size(), 2u);
  EXPECT_EQ(b.matches[0].point, 0);
  EXPECT_EQ(b.matches[1].point, 5);
  const double s0 = G(5, 15) * G(5, 20);
  const double incidence = std::acos(std::cos(5 * kDegree) * std::cos(20 * kDegree)) / kDegree;
  const double s5 = G(5, 15) * G(incidence - 20, 20);
  EXPECT_NEAR(b.matches[0].s_patch, s0, 1e-12);
  EXPECT_NEAR(b.matches[1].s_patch, s5, 1e-9);
  EXPECT_NEAR(b.image_similarity, (s0 + s5) / 2, 1e-9);
  EXPECT_GT(b.image_similarity, 0.85);
  EXPECT_TRUE(b.too_similar);

  // (1, 2): p0 only: 35 degrees apart, incidences 30 and 5.
  const ImagePairMatchSet& c = m.pairs[2];
  EXPECT_EQ(c.image_i, 1);
  EXPECT_EQ(c.image_j, 2);
  ASSERT_EQ(c.matches.size(), 1u);
  EXPECT_NEAR(c.image_similarity, G(35, 15) * G(25, 20), 1e-12);
  EXPECT_FALSE(c.too_similar);

  EXPECT_EQ(m.stats.points_used, 3u);
  EXPECT_EQ(m.stats.points_discarded, 1u);
  EXPECT_EQ(m.stats.points_without_normal, 1u);
  EXPECT_EQ(m.stats.observations_ambiguous, 2u);
  EXPECT_EQ(m.stats.pairs, 3u);
  EXPECT_EQ(m.stats.pairs_too_similar, 1u);
  EXPECT_EQ(m.stats.correspondences, 5u);
}

TEST(MatchSets, Options) {
  const Fixture f;
  MatchSetOptions o;
  o.min_matches = 2;
  o.max_image_similarity = 0.95;
  const MatchSets m = BuildMatchSets(f.scene, f.keep, f.normals, o);
  ASSERT_EQ(m.pairs.size(), 2u);  // (1, 2) has one match only
  EXPECT_FALSE(m.pairs[0].too_similar);
  EXPECT_FALSE(m.pairs[1].too_similar);

  o = {};
  o.similarity.sigma_intersection_deg = 30;
  const MatchSets wide = BuildMatchSets(f.scene, f.keep, f.normals, o);
  EXPECT_NEAR(wide.pairs[0].image_similarity, G(30, 30) * G(30, 20), 1e-12);

  // An empty mask keeps everything: p3 joins pair (0, 2).
  const MatchSets all = BuildMatchSets(f.scene, {}, f.normals);
  EXPECT_EQ(all.pairs[1].matches.size(), 3u);
  EXPECT_EQ(all.stats.points_discarded, 0u);
}

TEST(MatchSets, RejectsBadInput) {
  const Fixture f;
  MatchSetOptions o;
  o.min_matches = 0;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.max_image_similarity = std::nan("");
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.similarity.sigma_incidence_deg = -1;
  EXPECT_THROW(BuildMatchSets(f.scene, f.keep, f.normals, o), Error);
  EXPECT_THROW(BuildMatchSets(f.scene, f.keep, {}), Error);
  EXPECT_THROW(BuildMatchSets(f.scene, {true, false}, f.normals), Error);
  EXPECT_TRUE(BuildMatchSets(SceneGeometry{}, {}, {}).pairs.empty());
}

}  // namespace
}  // namespace geodesc
