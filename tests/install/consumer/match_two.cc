// Extracts and matches two images with an installed geodesc: the README's
// C++ example, plus the argument handling a test needs.
#include <geodesc/geodesc.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: match_two MODEL A B\n";
    return 2;
  }
  try {
    geodesc::ExtractionOptions options;
    options.model_path = argv[1];
    options.detector.max_keypoints = 1000;
    geodesc::FeatureExtractor extractor(options);
    geodesc::FeatureSet a = extractor.Extract(geodesc::LoadGrayImage(argv[2]));
    geodesc::FeatureSet b = extractor.Extract(geodesc::LoadGrayImage(argv[3]));
    geodesc::PairMatchOptions matching;
    matching.matching.ratio = geodesc::DefaultRatio(a.kind);
    matching.verification.model = geodesc::GeometryModel::kHomography;
    geodesc::PairMatchResult result = geodesc::MatchFeatureSets(a, b, matching);
    std::cout << "keypoints " << a.size() << " " << b.size() << " putative " << result.num_putative()
              << " inliers " << result.num_inliers() << "\n";
  } catch (const geodesc::Error& e) {
    std::cerr << "match_two: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
