#include "common/factory/accel_factory.h"

#include "common/accel/classical.h"
#include "common/util/errors.h"
#include "common/accel/octree.h"
#include "common/set/tracer.h"

namespace setmpi {
SetOptions ToSetOptions(const Options& o) {
    SetOptions so;
    so.sizing = o.cellSizing;
    so.walk = o.setWalk;
    so.brickGrid = o.brickGrid;
    so.marking = o.marking;
    so.blankBypass = o.blankBypass;
    so.packets = o.packets;
    so.emptySkip = o.columnSkip;
    if (o.cellsX > 0) {
        so.cellsU = o.cellsX;
        so.cellsV = o.cellsY;
    }
    return so;
}

namespace {

OctreeOptions ToOctreeOptions(const Options& o) {
    OctreeOptions oo;
    oo.maxHeight = o.octreeHeight;
    oo.bucketSize = o.octreeBucket;
    oo.minVoxelFraction = float(o.octreeMinVoxel);
    return oo;
}

}  // namespace

std::unique_ptr<Accelerator> MakeAccelerator(const Scene& scene, const Options& options,
                                             StructureFacts& facts) {
    switch (options.accel) {
        case AccelKind::kClassical:
            return std::make_unique<Classical>(scene);
        case AccelKind::kOctree: {
            auto octree = std::make_unique<Octree>(scene, ToOctreeOptions(options));
            const OctreeStats& st = octree->Stats();
            facts.extra = {{"octree_nodes", st.nodes},
                           {"octree_leaves", st.leaves},
                           {"octree_empty_leaves", st.emptyLeaves},
                           {"octree_max_depth", uint64_t(st.maxDepth)},
                           {"octree_references", st.refs}};
            return octree;
        }
        case AccelKind::kSet: {
            auto set = std::make_unique<SetTracer>(scene, ToSetOptions(options));
            const SetStats& st = set->Structure().Stats();
            for (int a = 0; a < 3; ++a) facts.slices[a] = st.slices[a];
            facts.duplicatesRemoved = st.duplicatesRemoved;
            facts.cells = st.cells;
            facts.emptyCells = st.emptyCells;
            facts.extra = {{"set_references", st.references},
                           {"set_blank_boxes", st.blankBoxes},
                           {"set_blank_marks", st.blankMarks},
                           {"set_brick_records", set->BrickRecords()},
                           {"set_brick_grid_fine", set->ChosenBrickGrid() == BrickGrid::kFine}};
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
