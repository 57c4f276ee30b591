"""The match picture: colour kept, a spread subset of lines, all matches with
the outliers apart."""
import cv2
import numpy as np

import geodesc


def colourful(image):
    return int(np.count_nonzero(np.ptp(image.astype(int), axis=2) > 30))


def test_colour_and_subset(pair, features):
    _, paths, _ = pair
    images = [cv2.imread(str(p)) for p in paths]
    result = geodesc.match_features(*features, geometry="homography")
    none = geodesc.draw_matches(images[0], features[0], images[1], features[1], np.zeros((0, 2), np.int64))
    h, w = none.shape[:2]
    banner = h - 320
    assert w == 800 and banner > 0
    # The images are drawn as they are: in colour.
    np.testing.assert_array_equal(none[banner:, :400], images[0])
    gray = [cv2.cvtColor(i, cv2.COLOR_BGR2GRAY) for i in images]
    assert colourful(geodesc.draw_matches(gray[0], features[0], gray[1], features[1], np.zeros((0, 2), int))) < 100
    # Ten lines in ten colours.
    ten = geodesc.draw_matches(gray[0], features[0], gray[1], features[1], result["matches"], result["inliers"],
                               max_lines=10)
    colours = {tuple(c) for c in ten[banner:].reshape(-1, 3) if np.ptp(c.astype(int)) > 100}
    assert len({(b // 32, g // 32, r // 32) for b, g, r in colours}) >= 8
    # All matches: inliers above, outliers below.
    both = geodesc.draw_matches(images[0], features[0], images[1], features[1], result["matches"],
                                result["inliers"], all_matches=True)
    assert both.shape == (2 * h, w, 3)
