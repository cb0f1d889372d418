#include "common/factory/accel_factory.h"

#include "common/accel/classical.h"
#include "common/util/errors.h"
#include "common/accel/octree.h"
#include "common/set/set_octree.h"
#include "common/set/tracer.h"

namespace setmpi {

std::unique_ptr<Accelerator> MakeAccelerator(const Scene& scene, const AccelSettings& settings,
                                             StructureFacts& facts) {
    switch (settings.kind) {
        case AccelKind::kClassical:
            return std::make_unique<Classical>(scene);
        case AccelKind::kOctree: {
            auto octree = std::make_unique<Octree>(scene, settings.octree);
            const OctreeStats& st = octree->Stats();
            facts.extra = {{"octree_nodes", st.nodes},
                           {"octree_leaves", st.leaves},
                           {"octree_empty_leaves", st.emptyLeaves},
                           {"octree_max_depth", uint64_t(st.maxDepth)},
                           {"octree_references", st.refs}};
            return octree;
        }
        case AccelKind::kSetOctree: {
            OctreeOptions tree = settings.octree;
            tree.bucketSize = settings.setOctreeBucket;
            auto both = std::make_unique<SetOctree>(scene, settings.set, tree);
            const OctreeStats& st = both->Tree().Stats();
            facts.extra = {{"octree_nodes", st.nodes},
                           {"octree_leaves", st.leaves},
                           {"octree_empty_leaves", st.emptyLeaves},
                           {"octree_max_depth", uint64_t(st.maxDepth)},
                           {"octree_references", st.refs},
                           {"set_octree_spread_objects", both->Spread().size()}};
            // Per level: its leaves, how many are blank, the objects of its SETs, their bytes.
            const std::vector<SetOctree::Level>& levels = both->Levels();
            for (size_t d = 0; d < levels.size(); ++d) {
                const std::string at = "set_octree_level" + std::to_string(d) + "_";
                facts.extra.push_back({at + "leaves", levels[d].leaves});
                facts.extra.push_back({at + "blank_leaves", levels[d].blankLeaves});
                facts.extra.push_back({at + "set_leaves", levels[d].setLeaves});
                facts.extra.push_back({at + "references", levels[d].references});
                facts.extra.push_back({at + "bytes", levels[d].setBytes});
            }
            return both;
        }
        case AccelKind::kSet: {
            auto set = std::make_unique<SetTracer>(scene, settings.set);
            const SetStats& st = set->Structure().Stats();
            for (int a = 0; a < 3; ++a) facts.slices[a] = st.slices[a];
            facts.duplicatesRemoved = st.duplicatesRemoved;
            facts.cells = st.cells;
            facts.emptyCells = st.emptyCells;
            facts.extra = {{"set_references", st.references},
                           {"set_blank_boxes", st.blankBoxes},
                           {"set_blank_marks", st.blankMarks},
                           {"set_brick_records", set->BrickRecords()},
                           {"set_brick_grid_fine", set->ChosenBrickGrid() == BrickGrid::kFine},
                           {"set_brick_faces_per_box", uint64_t(set->Bricks().facesPerFineBox)},
                           {"set_budget_bytes", set->BudgetBytes()}};
            return set;
        }
    }
    return nullptr;
}

size_t EstimateAcceleratorBytes(const Scene& scene, const AccelSettings& settings) {
    switch (settings.kind) {
        case AccelKind::kClassical: return scene.NumPrims() * sizeof(uint32_t);
        case AccelKind::kOctree:
            return EstimateOctreeBytes(scene, settings.octree, settings.maxMemoryBytes);
        case AccelKind::kSet: return EstimateSetBytes(scene, settings.set);
        case AccelKind::kSetOctree:
            // Objects that straddle leaves are in several SETs: twice one SET, as a guess.
            return 2 * EstimateSetBytes(scene, settings.set) +
                   EstimateOctreeBytes(scene, settings.octree, settings.maxMemoryBytes);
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
