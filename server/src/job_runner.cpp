// The engine run of one job. See job_runner.hpp.
#include "job_runner.hpp"

#include "hdf5_provenance.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/units.hpp"

namespace mesoshock::service {

namespace {

namespace u = mesoshock::units;

// us_km_s is the main shock: the plastic wave of a material with strength (the elastic wave
// only when the drive stays below the elastic limit).
nlohmann::json slab_result_json(const SlabRunResult& r) {
  return {{"p_cal_gpa", u::pa_to_gpa(r.p_cal)},
          {"us_km_s", u::m_s_to_km_s(r.us)},
          {"us_elastic_km_s", u::m_s_to_km_s(r.us_elastic)},
          {"us_plastic_km_s", u::m_s_to_km_s(r.us_plastic)},
          {"hel_gpa", u::pa_to_gpa(r.hel)},
          {"plateau_noise", r.plateau_noise},
          {"stats", stats_to_json(r.run.stats)},
          {"field_summary", field_summary_to_json(r.run.field_summary)}};
}

}  // namespace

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
        out.engine_json = result_to_json(r);
        out.rho_solid = r.rho_solid;
        out.mean_diameter = r.mean_diameter;
        out.snapshots = field_series(r);  // the series asked for, then the end state
        out.frames = std::move(r.frames);
        break;
      }
      case EngineJob::Kind::kScene: {
        SceneRunResult r = run_scene(job.scene, observer, cancel);
        out.cancelled = r.cancelled;
        out.result = result_to_proto(r);
        out.engine_json = scene_result_to_json(r);
        out.snapshots.push_back(std::move(r.final_fields));
        out.frames = std::move(r.frames);
        break;
      }
      case EngineJob::Kind::kSlab: {
        SlabRunOptions slab_options;
        slab_options.transits = job.slab.transits;
        slab_options.skip_quiet = job.slab.skip_quiet;
        SlabRunResult r = run_slab(job.slab.material, job.slab.velocity, job.slab.cells,
                                   slab_options, observer, cancel);
        out.cancelled = r.run.cancelled;
        out.result = result_to_proto(r);
        out.engine_json = slab_result_json(r);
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
