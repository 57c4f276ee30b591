// How each image sees a 3D point's local plane: the 2x2 Jacobian from 2-D
// coordinates on the plane to pixels, at the point. For two images i, j of
// one point, J_j * J_i^-1 is the local affine map from image i to image j
// that the plane induces (its homography's Jacobian at the point): the true
// relative transform between two patches of a match set, which a keypoint
// frame network (orientation, affine shape) is trained to recover.
#pragma once

#include <Eigen/Core>

#include "sfm/scene_geometry.h"

namespace geodesc {

// An orthonormal basis (columns e1, e2) of the plane with this normal, a
// function of the normal alone, so that every image of a point measures its
// plane in the same coordinates. e1 x e2 = -normal / |normal|: a camera that
// sees the side the normal points to (as EstimateNormals orients it) gets a
// Jacobian of positive determinant, like a keypoint frame. Throws Error for
// a zero or non-finite normal.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& normal);

// d pixel / d (s, t) at s = t = 0 for the plane points point + basis * (s, t)
// seen by the pinhole `camera` (pixels per scene unit). Throws Error when the
// point is at or behind the camera.
Eigen::Matrix2d PlaneToImageJacobian(const ViewCamera& camera, const Eigen::Vector3d& point,
                                     const Eigen::Matrix<double, 3, 2>& basis);

}  // namespace geodesc
