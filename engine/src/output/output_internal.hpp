#pragma once
// Internal pieces of the output writers: publishing a finished file under its final name, the
// XDMF index, the raster image the PNG figures are drawn on.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesoshock/output.hpp"

namespace mesoshock::output {

// Files are written under "<path>.tmp" and renamed once complete: rename() within a directory is
// atomic on POSIX, so a reader sees the old file, no file, or the whole new file.
std::string temporary_path(const std::string& path);
// Renames tmp to path; on failure removes tmp and throws std::runtime_error naming path.
void publish(const std::string& tmp, const std::string& path);
// Writes the bytes to path (created or truncated) and syncs them to the disk, so that a full
// disk is reported here and not at some later write-back. On failure removes path and throws
// std::system_error carrying errno (std::errc::no_space_on_device on a full disk), its message
// "<who>: cannot write <path>: <reason>".
void write_file(const std::string& path, const void* data, std::size_t size, const char* who);

// PATH with its extension replaced by .xdmf (run.h5 -> run.xdmf).
std::string xdmf_path_for(const std::string& h5_path);
// The XDMF 3 index of the fields in h5_file_name (referenced by its name relative to the XDMF
// file, which sits beside it).
std::string xdmf_document(const std::string& h5_file_name,
                          const std::vector<FieldSnapshot>& snapshots);

// Units of a field by name, as the solver's snapshot names them ("" when unknown).
std::string field_units(std::string_view name);

// An 8-bit RGB raster, row 0 at the top.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes per pixel, row-major
  Image(int w, int h, std::uint32_t fill);
  void set(int x, int y, std::uint32_t colour);  // ignores pixels outside
  std::uint32_t get(int x, int y) const;
  void fill_rect(int x0, int y0, int x1, int y1, std::uint32_t colour);  // inclusive corners
  // Line of the given thickness (pixels), clipped to [cx0, cx1] x [cy0, cy1].
  void line(double x0, double y0, double x1, double y1, std::uint32_t colour, int thickness,
            int cx0, int cy0, int cx1, int cy1);
};

// Text in the built-in 5x7 bitmap font, each font pixel drawn as scale x scale; (x, y) is the top
// left corner. Letters are drawn upper case; characters without a glyph are drawn as a box.
void draw_text(Image& img, int x, int y, std::string_view text, std::uint32_t colour, int scale);
int text_width(std::string_view text, int scale);
constexpr int kGlyphHeight = 7;

// PNG (8-bit RGB) via libpng, through temporary_path() and publish().
void write_png(const std::string& path, const Image& img);

}  // namespace mesoshock::output
