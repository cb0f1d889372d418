// The pinhole camera of interface.md: ray directions through pixel centres, or through the
// (W+1) x (H+1) pixel-corner grid of the SPD procedure.
#pragma once

#include "common/geometry/geometry.h"
#include "common/geometry/scene_desc.h"

namespace setmpi {

class Camera {
public:
    // `origin` is the scene's local origin (world = origin + local).
    Camera(const CameraDesc& desc, const DVec3& origin);

    // Pixel centre (i, j) of a width x height image; i from the left, j from the top.
    Ray PixelRay(int i, int j, int width, int height) const;
    // Corner (i, j) of the (width+1) x (height+1) grid whose outer rows lie at +-angle/2.
    Ray CornerRay(int i, int j, int width, int height) const;
    // A ray through the image-plane point (x, y), both in pixel units of a width x height
    // image measured from the top-left corner, with vertical extent `spanPixels` = angle.
    Ray ThroughImagePoint(double x, double y, int width, int height, double spanPixels) const;

    const DVec3& Dir() const { return dir_; }

private:
    Vec3 localFrom_;
    DVec3 dir_, right_, up_;
    double tanHalf_ = 1.0;
};

}  // namespace setmpi
