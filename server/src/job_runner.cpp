// The engine run of one job. See job_runner.hpp.
#include "job_runner.hpp"

#include "hdf5_provenance.hpp"

namespace mesoshock::service {

double frame_density(const EngineJob& job) {
  return job.rho_solid > 0 ? job.rho_solid : 1.0;
}

EngineRunOutput run_engine_job(const EngineJob& job, RunObserver* observer,
                               const CancelToken* cancel) {
  EngineRunOutput out;
  try {
    switch (job.kind) {
      case EngineJob::Kind::kPowder: {
        PowderRunResult r = run_powder(job.powder, observer, cancel);
        out.cancelled = r.cancelled;
        out.result = result_to_proto(r);
        out.snapshots = field_series(r);  // the series asked for, then the end state
        out.frames = std::move(r.frames);
        break;
      }
      case EngineJob::Kind::kScene: {
        SceneRunResult r = run_scene(job.scene, observer, cancel);
        out.cancelled = r.cancelled;
        out.result = result_to_proto(r);
        out.snapshots.push_back(std::move(r.final_fields));
        out.frames = std::move(r.frames);
        break;
      }
      case EngineJob::Kind::kSlab: {
        SlabRunOptions slab_options;
        slab_options.transits = job.slab.transits;
        SlabRunResult r = run_slab(job.slab.material, job.slab.velocity, job.slab.cells,
                                   slab_options, observer, cancel);
        out.cancelled = r.run.cancelled;
        out.result = result_to_proto(r);
        out.snapshots.push_back(std::move(r.run.final_fields));
        out.frames = std::move(r.run.frames);
        break;
      }
    }
  } catch (const std::exception& e) {
    out = EngineRunOutput{};
    out.error = e.what();
    if (out.error.empty()) out.error = "engine error";
  }
  return out;
}

}  // namespace mesoshock::service
