#include "hdf5_provenance.hpp"

#include <nlohmann/json.hpp>

#include "mesoshock/general_scene.hpp"
#include "proto_json.hpp"

namespace mesoshock::service {

Hdf5Provenance hdf5_provenance(const v1::JobSpec& spec, const EngineJob& job) {
  Hdf5Provenance p;
  p.spec_json = message_to_json(spec);
  nlohmann::json table = nlohmann::json::array();
  switch (job.kind) {
    case EngineJob::Kind::kPowder:
      table.push_back(material_to_json(job.powder.material));
      break;
    case EngineJob::Kind::kScene:
      for (const MaterialParams& m : job.scene.materials) table.push_back(material_to_json(m));
      break;
    case EngineJob::Kind::kSlab:
      table.push_back(material_to_json(job.slab.material));
      break;
  }
  p.materials_json = table.dump();
  return p;
}

std::vector<FieldSnapshot> field_series(PowderRunResult& r) {
  std::vector<FieldSnapshot> out = std::move(r.snapshots);
  r.snapshots.clear();
  if (r.final_fields.nx > 0) out.push_back(std::move(r.final_fields));
  return out;
}

}  // namespace mesoshock::service
