#pragma once
// Output files: HDF5 fields and profiles with an XDMF index beside them (ParaView, VisIt), the
// last snapshot of such a file read back. Figures are in mesoshock/figures.hpp.
#include <string>
#include <vector>

#include "mesoshock/field_snapshot.hpp"
#include "mesoshock/run.hpp"

namespace mesoshock {

// What a file says about where it came from, as root attributes (JSON text).
struct Hdf5Provenance {
  std::string spec_json;       // the job as run (protobuf JSON mapping of its JobSpec)
  std::string materials_json;  // the material table: [{...material_to_json...}, ...]
};

// Writes PATH (HDF5: /fields/NNNN/<name>, /profiles/NNNN/<quantity>, the mesh, attributes with
// units and times; engine/src/output/hdf5_writer.cpp has the layout) and PATH with extension
// .xdmf beside it (one snapshot: a uniform grid; several: a temporal collection, a movie in
// ParaView). The snapshots of one file share one mesh. Writes to a temporary name and renames, so a
// half-written file is never presented as whole. Throws std::runtime_error on failure, leaving
// neither file nor a temporary behind; when the disk refuses the bytes, the std::system_error
// subclass carrying errno (std::errc::no_space_on_device on a full disk).
void write_hdf5(const std::string& path, const std::vector<FieldSnapshot>& snapshots,
                const std::vector<ProfileFrame>& frames, const Hdf5Provenance& about = {});

// Reads back a file written by write_hdf5: the last snapshot (the /fields group of the highest
// index) with the fields in `names`, in that order (every dataset of the group when empty).
// Values are float32 on disk and come back bit for bit. Throws std::runtime_error naming the
// file and what is missing or malformed (no file, no /fields, no snapshot, an attribute or a
// field absent, a field whose shape is not [ny][nx]).
FieldSnapshot read_hdf5_last_fields(const std::string& path,
                                    const std::vector<std::string>& names = {});

// Writes the XDMF index of the file at path beside it (path with extension .xdmf), naming the
// file by its own name: for a fields file copied or renamed (mesoshock fields). Throws
// std::runtime_error naming the file and what is missing.
void write_xdmf_index(const std::string& path);

}  // namespace mesoshock
