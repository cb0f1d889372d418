#include "app/settings.h"

namespace setmpi {

RenderSettings RenderSettingsOf(const Options& o) {
    RenderSettings r;
    r.mode = o.mode;
    r.spp = o.spp;
    r.adaptive = o.adaptive;
    r.seed = o.seed;
    r.threads = o.threads;
    r.maxDepth = o.maxDepth;
    r.cutoff = o.cutoff;
    r.aovCost = o.aovCost;
    r.shadowNormal = o.shadowNormal;
    return r;
}

SetOptions SetOptionsOf(const Options& o) {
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

AccelSettings AccelSettingsOf(const Options& o) {
    AccelSettings a;
    a.kind = o.accel;
    a.set = SetOptionsOf(o);
    a.octree.maxHeight = o.octreeHeight;
    a.octree.bucketSize = o.octreeBucket;
    a.octree.minVoxelFraction = float(o.octreeMinVoxel);
    a.maxMemoryBytes = o.maxMemoryBytes;
    return a;
}

SceneSettings SceneSettingsOf(const Options& o) {
    SceneSettings s;
    s.scenePath = o.scenePath;
    s.scale = o.scale;
    s.translate = o.translate;
    s.twoSided = o.twoSided;
    s.spd = o.spd;
    s.width = o.width;
    s.height = o.height;
    s.from = o.from;
    s.at = o.at;
    s.up = o.up;
    s.angle = o.angle;
    s.lights = o.lights;
    return s;
}

RoleSettings RoleSettingsOf(const Options& o) {
    RoleSettings r;
    r.render = RenderSettingsOf(o);
    r.dist = o.dist;
    return r;
}

}  // namespace setmpi
