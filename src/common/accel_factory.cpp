#include "accel_factory.h"

#include "classical.h"
#include "errors.h"
#include "octree.h"
#include "set_tracer.h"

namespace setmpi {
namespace {

SetOptions ToSetOptions(const Options& o) {
    SetOptions so;
    so.sizing = o.cellSizing;
    so.blankBypass = o.blankBypass;
    so.emptySkip = o.columnSkip;
    if (o.cellsX > 0) {
        so.cellsU = o.cellsX;
        so.cellsV = o.cellsY;
    }
    return so;
}

OctreeOptions ToOctreeOptions(const Options& o) {
    OctreeOptions oo;
    oo.maxHeight = o.octreeHeight;
    oo.bucketSize = o.octreeBucket;
    oo.minVoxelFraction = float(o.octreeMinVoxel);
    return oo;
}

}  // namespace

std::unique_ptr<Accelerator> MakeAccelerator(const Scene& scene, const Options& options,
                                             InfoList& info) {
    switch (options.accel) {
        case AccelKind::kClassical:
            return std::make_unique<Classical>(scene);
        case AccelKind::kOctree: {
            auto octree = std::make_unique<Octree>(scene, ToOctreeOptions(options));
            const OctreeStats& st = octree->Stats();
            info.emplace_back("octree_nodes", std::to_string(st.nodes));
            info.emplace_back("octree_leaves", std::to_string(st.leaves));
            info.emplace_back("octree_empty_leaves", std::to_string(st.emptyLeaves));
            info.emplace_back("octree_max_depth", std::to_string(st.maxDepth));
            info.emplace_back("octree_references", std::to_string(st.refs));
            return octree;
        }
        case AccelKind::kSet: {
            auto set = std::make_unique<SetTracer>(scene, ToSetOptions(options));
            const SetStats& st = set->Structure().Stats();
            info.emplace_back("set_slices_x", std::to_string(st.slices[0]));
            info.emplace_back("set_slices_y", std::to_string(st.slices[1]));
            info.emplace_back("set_slices_z", std::to_string(st.slices[2]));
            info.emplace_back("set_duplicates_removed", std::to_string(st.duplicatesRemoved));
            info.emplace_back("set_cells", std::to_string(st.cells));
            info.emplace_back("set_empty_cells", std::to_string(st.emptyCells));
            info.emplace_back("set_references", std::to_string(st.references));
            info.emplace_back("set_blank_boxes", std::to_string(st.blankBoxes));
            info.emplace_back("set_blank_marks", std::to_string(st.blankMarks));
            return set;
        }
    }
    return nullptr;
}

size_t EstimateAcceleratorBytes(const Scene& scene, const Options& options) {
    switch (options.accel) {
        case AccelKind::kClassical: return scene.NumPrims() * sizeof(uint32_t);
        case AccelKind::kOctree:
            return EstimateOctreeBytes(scene, ToOctreeOptions(options), options.maxMemoryBytes);
        case AccelKind::kSet: return EstimateSetBytes(scene, ToSetOptions(options));
    }
    return 0;
}

size_t SceneBytes(const Scene& s) {
    return s.prims.size() * sizeof(PrimRef) + s.spheres.size() * sizeof(Sphere) +
           s.triangles.size() * sizeof(Triangle) + s.polygons.size() * sizeof(Polygon) +
           s.polygonVertices.size() * sizeof(Vec3) + s.cones.size() * sizeof(Cone) +
           s.primBounds.size() * sizeof(Aabb) + s.vertexNormals.size() * sizeof(Vec3) +
           s.normalOffset.size() * sizeof(uint32_t);
}

}  // namespace setmpi
