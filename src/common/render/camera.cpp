#include "common/render/camera.h"

#include <cmath>

namespace setmpi {

Camera::Camera(const CameraDesc& desc, const DVec3& origin) {
    localFrom_ = Vec3(desc.from - origin);
    dir_ = glm::normalize(desc.at - desc.from);
    right_ = glm::normalize(glm::cross(dir_, desc.up));
    up_ = glm::cross(right_, dir_);
    tanHalf_ = std::tan(desc.angleDeg * M_PI / 360.0);
}

Ray Camera::ThroughImagePoint(double x, double y, int width, int height,
                              double spanPixels) const {
    // The vertical extent of `spanPixels` pixels maps to [-tan(angle/2), +tan(angle/2)].
    const double sx = (2.0 * x - width) / spanPixels * tanHalf_;
    const double sy = (2.0 * y - height) / spanPixels * tanHalf_;
    const DVec3 d = glm::normalize(dir_ + sx * right_ - sy * up_);
    Ray r;
    r.origin = localFrom_;
    r.dir = Vec3(d);
    r.t = Interval{0.0f, kInf};
    return r;
}

Ray Camera::PixelRay(int i, int j, int width, int height) const {
    return ThroughImagePoint(i + 0.5, j + 0.5, width, height, height);
}

Ray Camera::CornerRay(int i, int j, int width, int height) const {
    return ThroughImagePoint(i, j, width, height, height);
}

}  // namespace setmpi
