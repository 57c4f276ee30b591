#include "matching/homography_io.h"

#include <gtest/gtest.h>

#include "util/error.h"

namespace geodesc {
namespace {

std::string ErrorOfParse(const std::string& text) {
  try {
    ParseHomography(text, "H.yml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(HomographyIo, ReadsFileStorageAndPlainText) {
  cv::Mat H = (cv::Mat_<double>(3, 3) << 2, 0.1, 5, -0.1, 1.9, 3, 1e-5, 2e-5, 2);
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "H1to2" << H;
  cv::Mat a = ParseHomography(fs.releaseAndGetString(), "H.yml");
  cv::Mat b = ParseHomography("2 0.1 5\n-0.1 1.9 3\n1e-5 2e-5 2\n", "H1to2p");
  EXPECT_LT(cv::norm(a, H / 2, cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(b, H / 2, cv::NORM_INF), 1e-12);
}

// Found by fuzzing (fuzz/regressions/homography/huge-cols.yml): a matrix that
// claims billions of columns made OpenCV allocate them before we looked.
TEST(HomographyIo, DeclaredShapeIsCheckedBeforeAllocation) {
  const std::string huge =
      "%YAML:1.0\n---\nH: !!opencv-matrix\n   rows: 3\n   cols: 2000000000\n   dt: d\n"
      "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n";
  EXPECT_NE(ErrorOfParse(huge).find("H.yml: homography must be a 3x3 matrix"), std::string::npos);
  const std::string four =
      "%YAML:1.0\n---\nH: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 1., 0., 0., 1. ]\n";
  EXPECT_NE(ErrorOfParse(four).find("3x3"), std::string::npos);
  EXPECT_NE(ErrorOfParse("1 2 3\n4 5 6\n").find("expected 9 numbers"), std::string::npos);
  EXPECT_NE(ErrorOfParse("1 2 3\n2 4 6\n0 0 1\n").find("singular"), std::string::npos);
  EXPECT_NE(ErrorOfParse("").find("empty"), std::string::npos);
}

// Found by fuzzing (fuzz/regressions/homography/yaml-hang.yml): OpenCV's YAML
// reader never returned on this file; ours gives an error at once.
TEST(HomographyIo, DamagedYamlDoesNotHang) {
  const std::string hang =
      "%YAML:1.xxx\n---  cols: xx3\n   dt---  cols: xx3\n   dt:\nx1to2: !!orix\n   rows: 3\n   cols: xx3\n"
      "   dt:  :\nx1to2: !!orix\n   rows: 3\n   cols: xx3\n   dt:  d";
  EXPECT_NE(ErrorOfParse(hang).find("H.yml: homography must be a 3x3 matrix"), std::string::npos);
  EXPECT_NE(ErrorOfParse("%YAML:1.0\nH: !!opencv-matrix\n rows: 3\n cols: 3\n dt: d\n data: [ 1, 2 ]\n")
                .find("expected 9 numbers"),
            std::string::npos);
}

// Found by fuzzing (fuzz/regressions/homography/xml-nul-segv.xml): OpenCV's
// XML reader crashed on a NUL byte inside a tag.
TEST(HomographyIo, BinaryBytesAreRejectedBeforeOpenCVSeesThem) {
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n<H type_id=";
  xml += std::string(4, '\0');
  xml += "ncv-matrix\">\n<rows>3</rows><cols>3</cols><dt>d</dt><data>1 0 0 0 1 0 0 0 1</data></H>\n</opencv_storage>\n";
  EXPECT_NE(ErrorOfParse(xml).find("H.yml: not a text file"), std::string::npos);
}

// Found by fuzzing (fuzz/regressions/homography/xml-truncated-attribute-segv.xml):
// OpenCV's XML reader crashed on a file ending inside an attribute; XML is
// now read by our own reader too. The layout OpenCV writes still reads.
TEST(HomographyIo, DamagedXmlIsAnErrorAndOpenCVXmlStillReads) {
  const std::string damaged =
      "<?xml ?>\n<opencv_storage>\n<H1to2 id=\"o\xf0" "AMLx\">\n<rows>3</rows>\n  <cols>,3</cols>\n  <dt>d</dt><data>\n"
      "0.</data></H1to2>\n<orage>\n<H1to2 id=";
  EXPECT_NE(ErrorOfParse(damaged).find("3x3"), std::string::npos);
  cv::Mat H = (cv::Mat_<double>(3, 3) << 0.76, -0.3, 225.7, 0.33, 1.01, -77, 3.4e-4, -1.4e-5, 1);
  cv::FileStorage fs(".xml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "H13" << H;
  EXPECT_LT(cv::norm(ParseHomography(fs.releaseAndGetString(), "H.xml"), H, cv::NORM_INF), 1e-12);
}

}  // namespace
}  // namespace geodesc
