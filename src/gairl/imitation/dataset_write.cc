// Demonstration datasets in the Minari layout: the writer, which checks a Dataset before it
// writes anything and moves the finished files into place (reading is in dataset.cc).
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "gairl/core/error.h"
#include "gairl/core/sha256.h"
#include "gairl/imitation/dataset.h"
#include "gairl/imitation/dataset_metadata.h"
#include "gairl/imitation/hdf5_io.h"

namespace gairl {
namespace fs = std::filesystem;
namespace {

bool all_finite(const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

void check_space_data(const Mat& m, const Space& s, int cols, const std::string& field) {
  if (m.rows() != s.dim() || m.cols() != cols)
    throw ShapeError(fmt::format("{} is {} × {}, expected {} × {} for {}", field, m.rows(),
                                 m.cols(), s.dim(), cols, s.describe()));
  if (!all_finite(m.data(), static_cast<size_t>(m.size())))
    throw ShapeError(field + " holds a non-finite value");
  if (s.is_discrete())
    for (int t = 0; t < cols; ++t) {
      float v = m(0, t);
      if (v != std::floor(v) || v < 0 || v >= static_cast<float>(s.n()))
        throw ShapeError(
            fmt::format("{}[{}] = {} is not an index of {}", field, t, v, s.describe()));
    }
}

void check_for_writing(const Dataset& d, const std::string& name) {
  for (size_t i = 0; i < d.episodes.size(); ++i) {
    const Episode& e = d.episodes[i];
    const std::string ep = name + ": episode_" + std::to_string(i);
    const int T = e.steps();
    if (T < 1) throw ShapeError(ep + " has no steps");
    check_space_data(e.observations, d.info.observation_space, T + 1, ep + "/observations");
    check_space_data(e.actions, d.info.action_space, T, ep + "/actions");
    for (double r : e.rewards)
      if (!std::isfinite(r)) throw ShapeError(ep + "/rewards holds a non-finite value");
    auto flags = [&](const std::vector<uint8_t>& f, const char* field) {
      if (static_cast<int>(f.size()) != T)
        throw ShapeError(
            fmt::format("{}/{} has {} values, expected {} (one per step)", ep, field, f.size(), T));
      for (uint8_t v : f)
        if (v > 1) throw ShapeError(fmt::format("{}/{} holds {} (expected 0 or 1)", ep, field, v));
    };
    flags(e.terminations, "terminations");
    flags(e.truncations, "truncations");
  }
}

void write_space_data(hid_t g, const char* field, const Mat& m, const Space& s,
                      const h5::WriteOptions& o, const std::string& what) {
  const hsize_t rows = static_cast<hsize_t>(m.cols());
  if (s.is_discrete()) {
    std::vector<int64_t> v(m.cols());
    for (int t = 0; t < m.cols(); ++t) v[t] = static_cast<int64_t>(m(0, t));
    h5::write_i64(g, field, v.data(), {rows}, o, what);
  } else {
    // A column-major dim × rows matrix has the memory layout of a row-major rows × dim array.
    h5::write_f32(g, field, m.data(), {rows, static_cast<hsize_t>(m.rows())}, o, what);
  }
}

void write_hdf5(const fs::path& file, const Dataset& d) {
  auto lock = h5::lock();
  const std::string what = file.string();
  h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // Creation-order tracking as Minari's h5py files have it; the HDF5 1.10 file format, whose
  // metadata checksums detect damage to the file's structure and whose single-chunk index keeps
  // small datasets small (7.9 KB for 15 steps against 42 KB with the 1.8 format).
  if (!fcpl.ok() || !fapl.ok() ||
      H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0 ||
      H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST) < 0)
    throw IoError(what + ": cannot set up HDF5 properties: " + h5::last_error());
  h5::Handle f(H5Fcreate(what.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
  if (!f.ok()) throw IoError(what + ": cannot create: " + h5::last_error());
  h5::WriteOptions o;
  for (size_t i = 0; i < d.episodes.size(); ++i) {
    const Episode& e = d.episodes[i];
    const std::string ep = "episode_" + std::to_string(i);
    const std::string where = what + ": " + ep;
    h5::Handle g(H5Gcreate2(f.get(), ep.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) throw IoError(where + ": cannot create group: " + h5::last_error());
    h5::write_attr_i64(g.get(), "id", static_cast<int64_t>(i), where + "/id");
    h5::write_attr_i64(g.get(), "total_steps", e.steps(), where + "/total_steps");
    write_space_data(g.get(), "observations", e.observations, d.info.observation_space, o,
                     where + "/observations");
    write_space_data(g.get(), "actions", e.actions, d.info.action_space, o, where + "/actions");
    const auto T = static_cast<hsize_t>(e.steps());
    h5::write_f64(g.get(), "rewards", e.rewards.data(), {T}, o, where + "/rewards");
    h5::write_bool(g.get(), "terminations", e.terminations.data(), T, o, where + "/terminations");
    h5::write_bool(g.get(), "truncations", e.truncations.data(), T, o, where + "/truncations");
  }
  if (!f.close()) throw IoError(what + ": cannot finish writing: " + h5::last_error());
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw IoError(file.string() + ": cannot write");
}

}  // namespace

void write_dataset(const fs::path& dir, const Dataset& d) {
  const std::string name = detail::dataset_folder_name(dir);
  check_for_writing(d, name);
  if (!d.info.gairl.is_object()) throw IoError(name + ": DatasetInfo::gairl must be a JSON object");
  const fs::path data = dir / "data";
  std::error_code ec;
  fs::create_directories(data, ec);
  if (ec) throw IoError(data.string() + ": cannot create folder (" + ec.message() + ")");
  // Temporary names, then rename: readers never see a half-written file under the real name.
  const fs::path h5_tmp = data / "main_data.hdf5.tmp";
  const fs::path meta_tmp = data / "metadata.json.tmp";
  write_hdf5(h5_tmp, d);
  double size_mb = static_cast<double>(fs::file_size(h5_tmp, ec)) / 1e6;
  nlohmann::json meta = detail::metadata_json(d, ec ? 0.0 : size_mb);
  meta["gairl"]["sha256"] = {{"main_data.hdf5", sha256_file(h5_tmp)}};
  write_text(meta_tmp, meta.dump(2) + "\n");
  fs::rename(h5_tmp, data / "main_data.hdf5", ec);
  if (!ec) fs::rename(meta_tmp, data / "metadata.json", ec);
  if (ec)
    throw IoError(data.string() + ": cannot move the new files in place (" + ec.message() + ")");
}

}  // namespace gairl
