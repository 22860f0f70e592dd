#include "stereonav/io/stereo_products_io.hpp"

#include <utility>

#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/pfm.hpp"
#include "stereonav/io/ply.hpp"

namespace stereonav::io {

std::vector<std::string> writeStereoProducts(const std::filesystem::path& dir, const StereoProducts& p,
                                             int num_disparities) {
  ensureDirectory(dir);
  std::vector<std::string> written;
  writePfm(dir / "disparity.pfm", p.disparity);
  writeColourisedPng(dir / "disparity.png", p.disparity,
                         ColourScale{0.0f, static_cast<float>(num_disparities), "disparity px"});
  written = {"disparity.pfm", "disparity.png"};
  if (p.depth) {
    writePfm(dir / "depth.pfm", *p.depth);
    ColourScale scale = autoScale(*p.depth, "depth m");
    std::swap(scale.min_value, scale.max_value);  // near = red, far = blue, as for disparity
    writeColourisedPng(dir / "depth.png", *p.depth, scale);
    written.insert(written.end(), {"depth.pfm", "depth.png"});
  }
  if (p.points) {
    writePly(dir / "points.ply", *p.points);
    written.push_back("points.ply");
  }
  return written;
}

}  // namespace stereonav::io
