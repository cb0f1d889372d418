// What every rank of a distributed run counted (RankTotals), packed for the final gather, and
// what the host makes of all of them: the mpi section of the report, the end-of-run checks, and
// the --model prediction.
#pragma once

#include <cstdint>
#include <vector>

#include "au/au_role.h"
#include "app/options.h"
#include "pu/pu_role.h"
#include "dist/rank_layout.h"
#include "common/render/render.h"
#include "dist/router.h"
#include "common/report/run_report.h"
#include "dist/slice_storage.h"

namespace setmpi {

struct RankTotals {
    int32_t rank = 0;
    uint32_t roles = 0;
    double busy = 0, idle = 0, cpu = 0, idleCpu = 0;
    RouterStats router;  // not trivially copyable: packed field by field
    RenderStats render;
    PuCounters pu;
    AuRoleCounters au;
    uint64_t auFaces = 0, auBytes = 0, auSlices = 0;
    std::vector<SliceCount> slices;  // --hot-slices: candidates per slice of this rank's AU
};

// A rank's statistics for the report (its per_rank entry): every run's, or also the
// distributed run's.
RankReport DescribeRank(const RankTotals& t, const std::string& role, bool distributed);

std::vector<char> PackTotals(const RankTotals& t);
RankTotals UnpackTotals(const std::vector<char>& bytes);

// Fills the distributed part of `report` from every rank's totals; throws RuntimeFailure
// when the counts show a lost or duplicated ray or request.
void SummariseRun(const std::vector<RankTotals>& all, const RankLayout& layout, const Options& o,
                  const SliceStorage& storage, uint64_t raysReported, RunReport& report);
// --model: the predicted run time on the named machine, and on 2^1..2^7 of its nodes.
void ModelRun(const std::vector<RankTotals>& all, const RankLayout& layout, const Options& o,
              MpiReport& m);

const char* Name(Topology t);
const char* Name(Roles r);
const char* Name(Schedule s);
const char* Name(Scheme s);
const char* Name(Controller c);

}  // namespace setmpi
