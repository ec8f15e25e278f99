// Demonstration datasets in the Minari layout: the validating reader and the helpers training
// and `gairl demos info` use (the writer is in dataset_write.cc, the HDF5 calls in hdf5_io.cc,
// metadata.json in dataset_metadata.cc).
#include "gairl/imitation/dataset.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"
#include "gairl/imitation/dataset_metadata.h"
#include "gairl/imitation/hdf5_io.h"

namespace gairl {
namespace fs = std::filesystem;
namespace {

std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

// ---- reading ----

std::string read_text(const fs::path& file, const std::string& shown) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw IoError(shown + ": not a regular file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw IoError(shown + ": cannot read");
  return s.str();
}

// What the episodes must match: the env's spaces or the metadata's, and who says so.
struct Expect {
  Space obs, act;
  std::string by;  // "Hopper-v4" or "metadata.json"
};

void check_against_env(const DatasetInfo& info, const Env& env, const std::string& name) {
  if (info.env_id != env.id())
    throw IoError(fmt::format("{}: recorded on {}, not {} (metadata.json env_spec.id)", name,
                              info.env_id, env.id()));
  std::vector<std::string> problems;
  auto compare = [&](const char* what, const Space& ds, const Space& es) {
    if (ds.is_discrete() != es.is_discrete() || (ds.is_discrete() && ds.n() != es.n()))
      problems.push_back(
          fmt::format("{} space is {}, {} has {}", what, ds.describe(), env.id(), es.describe()));
    else if (!ds.is_discrete() && ds.dim() != es.dim())
      problems.push_back(
          fmt::format("{} has {} values, {} expects {}", what, ds.dim(), env.id(), es.dim()));
  };
  compare("observation", info.observation_space, env.observation_space());
  compare("action", info.action_space, env.action_space());
  if (!problems.empty()) {
    std::string s = name + ": ";
    for (size_t i = 0; i < problems.size(); ++i) s += (i ? "; " : "") + problems[i];
    throw IoError(s);
  }
}

class EpisodeReader {
 public:
  EpisodeReader(hid_t file, std::string name, const Expect& ex)
      : file_(file), name_(std::move(name)), ex_(ex) {}

  Episode read(int index) {
    const std::string ep = "episode_" + std::to_string(index);
    htri_t exists = H5Lexists(file_, ep.c_str(), H5P_DEFAULT);
    if (exists < 0) corrupt(ep);
    if (exists == 0) fail(ep + " is missing from data/main_data.hdf5");
    h5::Handle g(H5Gopen2(file_, ep.c_str(), H5P_DEFAULT), H5Gclose);
    if (!g.ok()) corrupt("group " + ep);
    const int64_t id = attribute(g.get(), ep, "id");
    if (id != index) fail(fmt::format("{} has attribute id = {} (expected {})", ep, id, index));
    const int64_t T = attribute(g.get(), ep, "total_steps");
    if (T < 0) fail(fmt::format("{} has total_steps = {}", ep, T));
    const auto steps = static_cast<hsize_t>(T);

    Episode e;
    e.observations = space_data(g.get(), ep, "observations", ex_.obs, steps + 1, "total_steps + 1",
                                "observation");
    e.actions = space_data(g.get(), ep, "actions", ex_.act, steps, "total_steps", "action");
    e.rewards = rewards(g.get(), ep, steps);
    e.terminations = flags(g.get(), ep, "terminations", steps);
    e.truncations = flags(g.get(), ep, "truncations", steps);
    return e;
  }

  [[noreturn]] void fail(const std::string& why) const { throw IoError(name_ + ": " + why); }

 private:
  [[noreturn]] void corrupt(const std::string& what) const {
    fail("cannot read " + what +
         " (data/main_data.hdf5 damaged or truncated?): " + h5::last_error());
  }

  int64_t attribute(hid_t g, const std::string& ep, const char* attr) const {
    htri_t exists = H5Aexists(g, attr);
    if (exists < 0) corrupt(ep + " attribute '" + attr + "'");
    if (exists == 0) fail(ep + " has no attribute '" + attr + "'");
    h5::TypeInfo t;
    hssize_t n = 0;
    if (!h5::attr_info(g, attr, &t, &n)) corrupt(ep + " attribute '" + attr + "'");
    if (t.cls != H5T_INTEGER || n != 1)
      fail(fmt::format("{} attribute '{}' must be one integer (got {} × {})", ep, attr, n,
                       t.name()));
    int64_t v = 0;
    if (!h5::read_attr_i64(g, attr, &v)) corrupt(ep + " attribute '" + attr + "'");
    return v;
  }

  h5::Handle open(hid_t g, const std::string& field, h5::TypeInfo* t,
                  std::vector<hsize_t>* dims) const {
    htri_t exists = H5Lexists(g, field.c_str(), H5P_DEFAULT);
    const std::string f = current_ + "/" + field;
    if (exists < 0) corrupt(f);
    if (exists == 0) fail(current_ + " has no dataset '" + field + "'");
    h5::Handle d(H5Dopen2(g, field.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.ok()) corrupt(f);
    if (!h5::dataset_shape(d.get(), t, dims)) corrupt(f);
    return d;
  }

  void check_rows(const std::string& f, const std::vector<hsize_t>& dims, hsize_t rows,
                  const char* rule, const std::vector<hsize_t>& expected_shape) const {
    if (dims.size() != expected_shape.size())
      fail(fmt::format("{} has shape {}, {} expects {}", f, shape_text(dims), ex_.by,
                       shape_text(expected_shape)));
    if (dims[0] != rows)
      fail(fmt::format("{} has {} rows, expected {} ({})", f, dims[0], rows, rule));
  }

  Mat space_data(hid_t g, const std::string& ep, const char* field, const Space& s, hsize_t rows,
                 const char* rule, const char* what) {
    current_ = ep;
    const std::string f = ep + "/" + field;
    h5::TypeInfo t;
    std::vector<hsize_t> dims;
    h5::Handle d = open(g, field, &t, &dims);
    const auto dim = static_cast<hsize_t>(s.dim());
    if (s.is_discrete()) {
      if (t.cls != H5T_INTEGER)
        fail(fmt::format("{} has dtype {}, expected an integer type for {}'s {} space {}", f,
                         t.name(), ex_.by, what, s.describe()));
      check_rows(f, dims, rows, rule, {rows});
      std::vector<int64_t> v;
      if (!h5::read_i64(d.get(), &v)) corrupt(f);
      Mat m(1, static_cast<Eigen::Index>(rows));
      for (hsize_t i = 0; i < rows; ++i) {
        if (v[i] < 0 || v[i] >= s.n())
          fail(fmt::format("{}[{}] = {} is outside {}'s {} space {}", f, i, v[i], ex_.by, what,
                           s.describe()));
        m(0, static_cast<Eigen::Index>(i)) = static_cast<float>(v[i]);
      }
      return m;
    }
    if (t.cls != H5T_FLOAT)
      fail(fmt::format("{} has dtype {}, expected float32 for {}'s {} space {}", f, t.name(),
                       ex_.by, what, s.describe()));
    check_rows(f, dims, rows, rule, {rows, dim});
    if (dims[1] != dim)
      fail(fmt::format("{} has {} columns, {} expects {}", f, dims[1], ex_.by, dim));
    std::vector<float> v;
    if (!h5::read_f32(d.get(), &v)) corrupt(f);
    Mat m(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(rows));
    if (!v.empty()) std::memcpy(m.data(), v.data(), v.size() * sizeof(float));
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      if (!m.col(c).allFinite()) fail(fmt::format("{} row {} holds a non-finite value", f, c));
    return m;
  }

  std::vector<double> rewards(hid_t g, const std::string& ep, hsize_t steps) {
    current_ = ep;
    const std::string f = ep + "/rewards";
    h5::TypeInfo t;
    std::vector<hsize_t> dims;
    h5::Handle d = open(g, "rewards", &t, &dims);
    if (t.cls != H5T_FLOAT && t.cls != H5T_INTEGER)
      fail(f + " has dtype " + t.name() + ", expected float64");
    check_rows(f, dims, steps, "total_steps", {steps});
    std::vector<double> v;
    if (!h5::read_f64(d.get(), &v)) corrupt(f);
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) fail(fmt::format("{}[{}] is not finite", f, i));
    return v;
  }

  std::vector<uint8_t> flags(hid_t g, const std::string& ep, const char* field, hsize_t steps) {
    current_ = ep;
    const std::string f = ep + "/" + field;
    h5::TypeInfo t;
    std::vector<hsize_t> dims;
    h5::Handle d = open(g, field, &t, &dims);
    bool ok_type = t.is_bool_enum || (t.cls == H5T_INTEGER && t.size == 1);
    if (!ok_type) fail(f + " has dtype " + t.name() + ", expected bool");
    check_rows(f, dims, steps, "total_steps", {steps});
    std::vector<uint8_t> v;
    if (!h5::read_u8(d.get(), t, &v)) corrupt(f);
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i] > 1) fail(fmt::format("{}[{}] = {} (expected 0 or 1)", f, i, v[i]));
    return v;
  }

  hid_t file_;
  std::string name_;
  const Expect& ex_;
  std::string current_;  // the episode group being read, for messages
};

Dataset read_impl(const fs::path& dir, const Env* env) {
  const std::string name = detail::dataset_folder_name(dir);
  Dataset d;
  d.info = read_dataset_info(dir);
  Expect ex{d.info.observation_space, d.info.action_space, "metadata.json"};
  if (env) {
    check_against_env(d.info, *env, name);
    ex = Expect{env->observation_space(), env->action_space(), env->id()};
  }
  const fs::path file = dir / "data" / "main_data.hdf5";
  const std::string shown = name + "/data/main_data.hdf5";
  std::error_code ec;
  if (!fs::exists(file, ec)) throw IoError(name + ": no data/main_data.hdf5");
  if (!fs::is_regular_file(file, ec)) throw IoError(shown + ": not a regular file");

  auto lock = h5::lock();
  h5::Handle f(H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.ok())
    throw IoError(shown +
                  ": not a readable HDF5 file (truncated or corrupt?): " + h5::last_error());
  H5G_info_t gi;
  if (H5Gget_info(f.get(), &gi) < 0)
    throw IoError(shown + ": cannot list its groups: " + h5::last_error());
  if (gi.nlinks != static_cast<hsize_t>(d.info.total_episodes))
    throw IoError(
        fmt::format("{}: data/main_data.hdf5 holds {} groups, metadata.json says "
                    "total_episodes = {}",
                    name, gi.nlinks, d.info.total_episodes));
  EpisodeReader reader(f.get(), name, ex);
  int64_t steps = 0;
  d.episodes.reserve(static_cast<size_t>(d.info.total_episodes));
  for (int i = 0; i < d.info.total_episodes; ++i) {
    d.episodes.push_back(reader.read(i));
    steps += d.episodes.back().steps();
  }
  if (steps != d.info.total_steps)
    reader.fail(fmt::format("metadata.json says total_steps = {}, the episodes hold {}",
                            d.info.total_steps, steps));
  // Last, as in Policy::load: what parses but is not the file that was written fails here.
  detail::check_data_digest(dir, d.info, name);
  return d;
}

}  // namespace

std::string detail::dataset_folder_name(const fs::path& dir) {
  std::string s = dir.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

double Episode::total_return() const {
  double s = 0;
  for (double r : rewards) s += r;
  return s;
}

bool Episode::operator==(const Episode& o) const {
  return observations.rows() == o.observations.rows() &&
         observations.cols() == o.observations.cols() && observations == o.observations &&
         actions.rows() == o.actions.rows() && actions.cols() == o.actions.cols() &&
         actions == o.actions && rewards == o.rewards && terminations == o.terminations &&
         truncations == o.truncations;
}

int64_t Dataset::total_steps() const {
  int64_t s = 0;
  for (const auto& e : episodes) s += e.steps();
  return s;
}

DatasetInfo dataset_info_for(const Env& env) {
  DatasetInfo info;
  info.env_id = env.id();
  info.max_episode_steps = env.spec().max_episode_steps;
  info.reward_threshold = env.spec().reward_threshold;
  info.observation_space = env.observation_space();
  info.action_space = env.action_space();
  return info;
}

DatasetInfo read_dataset_info(const fs::path& dir) {
  const std::string name = detail::dataset_folder_name(dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(name + ": no such dataset folder");
  const fs::path meta = dir / "data" / "metadata.json";
  if (!fs::exists(meta, ec))
    throw IoError(name + ": no data/metadata.json (not a Minari dataset folder?)");
  const std::string shown = name + "/data/metadata.json";
  return detail::parse_metadata(read_text(meta, shown), shown);
}

Dataset read_dataset(const fs::path& dir) { return read_impl(dir, nullptr); }
Dataset read_dataset(const fs::path& dir, const Env& env) { return read_impl(dir, &env); }

StateActionPairs state_action_pairs(const Dataset& d) {
  const auto n = static_cast<Eigen::Index>(d.total_steps());
  StateActionPairs p;
  p.observations.resize(d.info.observation_space.dim(), n);
  p.actions.resize(d.info.action_space.dim(), n);
  Eigen::Index c = 0;
  for (const auto& e : d.episodes) {
    const int T = e.steps();
    p.observations.middleCols(c, T) = e.observations.leftCols(T);
    p.actions.middleCols(c, T) = e.actions;
    c += T;
  }
  return p;
}

ReturnStats episode_returns(const Dataset& d) {
  ReturnStats r;
  r.episodes = static_cast<int>(d.episodes.size());
  if (d.episodes.empty()) return r;
  std::vector<double> g;
  for (const auto& e : d.episodes) g.push_back(e.total_return());
  double sum = 0;
  for (double v : g) sum += v;
  r.mean = sum / static_cast<double>(g.size());
  double ss = 0;
  for (double v : g) ss += (v - r.mean) * (v - r.mean);
  r.std = std::sqrt(ss / static_cast<double>(g.size()));
  r.min = *std::min_element(g.begin(), g.end());
  r.max = *std::max_element(g.begin(), g.end());
  return r;
}

std::string describe(const Dataset& d, const fs::path& dir) {
  const DatasetInfo& i = d.info;
  ReturnStats r = episode_returns(d);
  int min_len = 0, max_len = 0, terminated = 0, truncated = 0;
  for (size_t k = 0; k < d.episodes.size(); ++k) {
    const Episode& e = d.episodes[k];
    min_len = k ? std::min(min_len, e.steps()) : e.steps();
    max_len = k ? std::max(max_len, e.steps()) : e.steps();
    if (e.steps() > 0 && e.terminations.back())
      ++terminated;
    else if (e.steps() > 0 && e.truncations.back())
      ++truncated;
  }
  const int open = static_cast<int>(d.episodes.size()) - terminated - truncated;
  std::string s;
  s += fmt::format("dataset      {}  ({})\n", i.dataset_id, detail::dataset_folder_name(dir));
  s += fmt::format("environment  {}", i.env_id);
  if (i.max_episode_steps > 0) s += fmt::format("  (time limit {} steps)", i.max_episode_steps);
  s += fmt::format("\nobservation  {}\naction       {}\n", i.observation_space.describe(),
                   i.action_space.describe());
  s += fmt::format("episodes     {}  ({} steps; length {} … {}, mean {:.1f})\n", d.episodes.size(),
                   d.total_steps(), min_len, max_len,
                   d.episodes.empty() ? 0.0
                                      : static_cast<double>(d.total_steps()) /
                                            static_cast<double>(d.episodes.size()));
  s += fmt::format("return       {:.2f} ± {:.2f}  (min {:.2f}, max {:.2f})\n", r.mean, r.std, r.min,
                   r.max);
  s += fmt::format("episode end  {} terminated, {} truncated, {} cut off\n", terminated, truncated,
                   open);
  if (!i.algorithm_name.empty()) s += "algorithm    " + i.algorithm_name + "\n";
  if (!i.author.empty()) s += "author       " + i.author + "\n";
  if (!i.minari_version.empty()) s += "minari       " + i.minari_version + "\n";
  for (const auto& [k, v] : i.gairl.items()) {
    if (k == "return_mean" || k == "return_std" || k == "episode_returns") continue;
    std::string text = v.is_string() ? v.get<std::string>() : v.dump();
    s += fmt::format("{:<12} {}\n", k, text);
  }
  if (!i.description.empty()) s += "\n" + i.description + "\n";
  return s;
}

}  // namespace gairl
