#pragma once
// verify()'s task part (task_verification.cpp): the analytic task and one crude run of the task system.
#include "mmrel/core/analysis/task_reliability.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/run_control.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc::verify_detail {

/// The task's analytic values and, unless analytic_only, one crude run of the task system (every arm at
/// every step per sample) for the per-step and first-passage estimates, with the importance-sampled
/// first passages that task.estimator asks for. `analysis_progress` follows the analytic part.
TaskVerification verifyTask(const Scenario& scenario, const SystemGeometry& geometry,
                            const VerifyOptions& options, const RunControl& run,
                            const TaskProgress& analysis_progress = {});

}  // namespace mmrel::mc::verify_detail
