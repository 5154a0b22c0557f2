#include "io/state_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "parallel/communicator.h"
#include "parallel/distributed_domain.h"
#include "io/hdf5_file.h"
#include "io/xdmf.h"
#include "scene/run_record.h"
#include "scene/scene.h"

namespace ohm {

namespace {
void write_domain(h5::File& f, const Domain& d, double time) {
  const std::size_t n = d.count(), m = d.bond_count();
  std::vector<double> position(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    position[3 * i] = d.x[i];
    position[3 * i + 1] = d.y[i];
    position[3 * i + 2] = d.z[i];
  }
  std::vector<std::int32_t> neighbors(n);
  for (std::size_t i = 0; i < n; ++i) neighbors[i] = d.bonds.degree(static_cast<index_t>(i));
  std::vector<std::int64_t> pairs(2 * m);
  for (std::size_t b = 0; b < m; ++b) {
    pairs[2 * b] = d.bonds.first[b];
    pairs[2 * b + 1] = d.bonds.second[b];
  }
  f.write("/elements/position", position, {n, 3});
  f.write("/elements/radius", d.radius, {n});
  f.write("/elements/material", d.material, {n});
  f.write("/elements/neighbors", neighbors, {n});
  f.write("/bonds/pairs", pairs, {m, 2});
  f.write("/bonds/length", d.bonds.length, {m});
  for (std::size_t k = 0; k < d.materials.size(); ++k) {
    const std::string group = "/materials/" + std::to_string(k);
    f.write(group + "/id", std::vector<std::int32_t>{static_cast<std::int32_t>(k)}, {1});
    f.attribute(group, "name", d.materials[k].name);
    for (const auto& field : material_properties) f.attribute(group, field.key, d.materials[k].*field.member);
  }
  if (!d.figures.empty()) {
    // Generation figures (packing quality) as attributes of /packing, with
    // their names in order in the attribute `figures`.
    std::string names;
    for (const auto& [name, value] : d.figures) names += (names.empty() ? "" : ",") + name;
    f.create_group("/packing");
    f.attribute("/packing", "figures", names);
    for (const auto& [name, value] : d.figures) f.attribute("/packing", name, value);
  }
  f.attribute("/", "format", std::string(state_format));
  f.attribute("/", "format_version", state_format_version);
  f.attribute("/", "ohmdem_version", std::string(OHMDEM_VERSION));
  f.attribute("/", "time", time);
  f.attribute("/", "bond_tolerance", d.bond_tolerance);
  const Aabb& b = d.container_bounds;
  f.attribute("/", "container_min", std::vector<double>{b.min.x(), b.min.y(), b.min.z()});
  f.attribute("/", "container_max", std::vector<double>{b.max.x(), b.max.y(), b.max.z()});
  f.attribute("/", "container_volume", d.container_volume);
}

XdmfGrid domain_grid(const Domain& d) {
  XdmfGrid g;
  g.element_count = d.count();
  g.bond_count = d.bond_count();
  g.element_fields = {{"radius", "/elements/radius"},
                      {"material", "/elements/material", true, 4},
                      {"neighbors", "/elements/neighbors", true, 4}};
  g.bond_fields = {{"length", "/bonds/length"}};
  return g;
}

[[noreturn]] void damaged(const std::string& path, const std::string& what) {
  throw FileError(path + ": not a valid ohmdem state file: " + what);
}

Vec3 vec3_attribute(const h5::File& f, const char* name) {
  const auto v = f.read_attribute_doubles("/", name);
  if (v.size() != 3) damaged(f.path(), std::string("attribute ") + name + " must hold 3 numbers");
  return {v[0], v[1], v[2]};
}
}  // namespace

std::string xdmf_path_for(const std::string& h5_path) {
  return std::filesystem::path(h5_path).replace_extension(".xmf").string();
}

namespace {
// With mechanics: each element's displacement from the rest state, x y z
// per element, and 1 per intact bond, 0 per broken one.
std::vector<double> displacements(const BondedMechanics& loop) {
  std::vector<double> u(3 * loop.count());
  for (std::size_t i = 0; i < loop.count(); ++i)
    for (int c = 0; c < 3; ++c) u[3 * i + c] = loop.displacement(i)[c];
  return u;
}
std::vector<double> intact_bonds(const BondedMechanics& loop) {
  std::vector<double> v(loop.bonds().bond_count());
  for (std::size_t b = 0; b < v.size(); ++b) v[b] = loop.intact(b) ? 1.0 : 0.0;
  return v;
}

// Writes the state through temporaries: extra(f, grid) adds a model's fields.
template <class Extra>
void save_state(const Domain& d, const std::string& path, double time, Extra&& extra) {
  AtomicOutput h5_out(path);
  AtomicOutput xdmf_out(xdmf_path_for(path));
  XdmfGrid grid = domain_grid(d);
  {
    h5::File f = h5::File::create(h5_out.temporary());
    write_domain(f, d, time);
    extra(f, grid);
    f.close();
  }
  {
    std::ofstream x(xdmf_out.temporary());
    x << xdmf_document(std::filesystem::path(path).filename().string(), grid);
    x.close();
    if (!x) throw FileError("cannot write '" + xdmf_out.temporary() + "'");
  }
  h5_out.commit();
  xdmf_out.commit();
}
}  // namespace

// Rank 0 holds the whole domain (on every rank, or held as shares:
// parallel/distributed_domain.h), and a scene's fields solved on the ranks'
// shares are gathered to it first, so rank 0 writes for all: the file is the
// same whatever the rank count.
void save_domain(const Domain& d, const std::string& path) {
  Communicator::world().on_first_rank([&] { save_state(d, path, 0.0, [](h5::File&, XdmfGrid&) {}); });
}

void save_domain(const DistributedDomain& d, const std::string& path) {
  d.ranks().on_first_rank([&] { save_state(*d.whole(), path, 0.0, [](h5::File&, XdmfGrid&) {}); });
}

void save_scene(Scene& s, const std::string& path) {
  const WholeElectricFields whole(s, GatherTo::first_rank);
  Communicator::world().on_first_rank([&] { write_scene_file(s, path, [](h5::File&) {}); });
}

void write_scene_file(const Scene& s, const std::string& path, const std::function<void(h5::File&)>& more) {
  save_state(*s.domain, path, s.time, [&](h5::File& f, XdmfGrid& grid) {
    more(f);
    const std::size_t n = s.domain->count(), m = s.domain->bond_count();
    // Each field is written once and listed once in the XDMF grid.
    auto element_field = [&](const char* name, const std::vector<double>& v) {
      f.write(std::string("/elements/") + name, v, {n});
      grid.element_fields.push_back({name, std::string("/elements/") + name});
    };
    auto bond_field = [&](const char* name, const std::vector<double>& v) {
      f.write(std::string("/bonds/") + name, v, {m});
      grid.bond_fields.push_back({name, std::string("/bonds/") + name});
    };
    if (s.thermal && s.thermal->temperature.size() == n) element_field("temperature", s.thermal->temperature);
    if (s.mechanics) {
      f.write("/elements/displacement", displacements(*s.mechanics->loop), {n, 3});
      grid.element_fields.push_back({"displacement", "/elements/displacement", false, 8, 3});
      bond_field("intact", intact_bonds(*s.mechanics->loop));
    }
    if (!s.electric || !s.electric->network) return;
    const ElectricalNetwork& net = *s.electric->network;
    element_field("surface", net.surface);
    element_field("volume_fraction", net.volume_fraction);
    bond_field("surface", net.bond_surface);
    bond_field("conductance", net.conductance);
    if (!s.electric->solution) return;
    const ElectricSolution& r = *s.electric->solution;
    element_field("potential", r.potential);
    bond_field("current", r.current);
    bond_field("voltage", r.voltage_drop);
    const auto& potentials = s.electric->conditions.potentials;
    for (std::size_t k = 0; k < potentials.size(); ++k) {
      const std::string group = "/electrodes/" + potentials[k].name;
      f.write(group + "/elements", std::vector<std::int64_t>(potentials[k].elements.begin(), potentials[k].elements.end()),
              {potentials[k].elements.size()});
      f.attribute(group, "potential", potentials[k].value);
      f.attribute(group, "current", r.electrode_current[k]);
    }
    f.attribute("/", "resistance", r.resistance);
  });
}

struct TimeSeriesWriter::Impl {
  AtomicOutput h5_out, xdmf_out;
  std::string path;
  h5::File file;
  XdmfGrid base;
  std::vector<XdmfGrid> grids;
  Impl(const std::string& p) : h5_out(p), xdmf_out(xdmf_path_for(p)), path(p), file(h5::File::create(h5_out.temporary())) {}
};

// Rank 0 writes the series for all ranks; the others keep no file (impl_ null).
TimeSeriesWriter::TimeSeriesWriter(const Scene& s, const std::string& path) {
  Communicator::world().on_first_rank([&] {
    impl_ = std::make_unique<Impl>(path);
    impl_->base = domain_grid(*s.domain);
    write_domain(impl_->file, *s.domain, s.time);
    impl_->file.create_group("/steps");
  });
}

TimeSeriesWriter::~TimeSeriesWriter() = default;

std::size_t TimeSeriesWriter::steps() const { return steps_; }

void TimeSeriesWriter::write_step(Scene& s) {
  ++steps_;
  const WholeElectricFields whole(s, GatherTo::first_rank);
  Communicator::world().on_first_rank([&] { write_step_here(s); });
}

void TimeSeriesWriter::write_step_here(const Scene& s) {
  h5::File& f = impl_->file;
  const std::string group = "/steps/" + std::to_string(impl_->grids.size());
  f.create_group(group);
  f.attribute(group, "time", s.time);
  XdmfGrid grid = impl_->base;
  grid.time = s.time;
  const std::size_t n = s.domain->count(), m = s.domain->bond_count();
  auto field = [&](const char* name, const std::vector<double>& v, std::size_t size, std::vector<XdmfField>& list) {
    f.write(group + "/" + name, v, {size});
    list.push_back({name, group + "/" + name});
  };
  if (s.thermal && s.thermal->temperature.size() == n) field("temperature", s.thermal->temperature, n, grid.element_fields);
  if (s.electric && s.electric->solution) {
    field("potential", s.electric->solution->potential, n, grid.element_fields);
    field("current", s.electric->solution->current, m, grid.bond_fields);
  }
  if (s.mechanics) {
    f.write(group + "/displacement", displacements(*s.mechanics->loop), {n, 3});
    grid.element_fields.push_back({"displacement", group + "/displacement", false, 8, 3});
    field("intact", intact_bonds(*s.mechanics->loop), m, grid.bond_fields);
  }
  impl_->grids.push_back(std::move(grid));
}

void TimeSeriesWriter::finish(const RunRecord& record) {
  Communicator::world().on_first_rank([&] { finish_here(record); });
}

void TimeSeriesWriter::finish_here(const RunRecord& record) {
  h5::File& f = impl_->file;
  if (const std::size_t k = record.rows(); k > 0) {
    f.write("/series/time", record.time, {k});
    f.write("/series/broken_bonds", record.broken_bonds, {k});
    if (!record.resistance.empty()) f.write("/series/resistance", record.resistance, {k});
    for (std::size_t e = 0; e < record.electrode_names.size(); ++e)
      f.write("/series/electrodes/" + record.electrode_names[e] + "/current", record.electrode_current[e], {k});
    for (std::size_t q = 0; q < record.sensor_names.size(); ++q) {
      const std::string group = "/series/sensors/" + record.sensor_names[q];
      f.write(group + "/reaction", record.reaction[q], {k, 3});
      f.write(group + "/displacement", record.displacement[q], {k, 3});
    }
  }
  f.attribute("/", "steps", static_cast<double>(impl_->grids.size()));
  impl_->file.close();
  {
    std::ofstream x(impl_->xdmf_out.temporary());
    x << xdmf_time_series(std::filesystem::path(impl_->path).filename().string(), impl_->grids);
    x.close();
    if (!x) throw FileError("cannot write '" + impl_->xdmf_out.temporary() + "'");
  }
  impl_->h5_out.commit();
  impl_->xdmf_out.commit();
}

Domain load_domain(const std::string& path) {
  const h5::File f = h5::File::open_read(path);
  if (!f.has_attribute("/", "format") || f.read_attribute_string("/", "format") != state_format)
    damaged(path, "it has no attribute format = \"ohmdem-state\" (an HDF5 file from another program?)");
  if (f.read_attribute_double("/", "format_version") > state_format_version)
    damaged(path, "it was written by a newer ohmdem (format version " +
                      std::to_string(f.read_attribute_double("/", "format_version")) + ")");
  Domain d;
  std::vector<hsize_t> dims;
  const std::vector<double> position = f.read_double("/elements/position", dims);
  if (dims.size() != 2 || dims[1] != 3) damaged(path, "/elements/position must be [N,3]");
  const std::size_t n = dims[0];
  d.x.resize(n);
  d.y.resize(n);
  d.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    d.x[i] = position[3 * i];
    d.y[i] = position[3 * i + 1];
    d.z[i] = position[3 * i + 2];
  }
  d.radius = f.read_double("/elements/radius", dims);
  if (dims.size() != 1 || dims[0] != n) damaged(path, "/elements/radius must be [N]");
  const std::vector<std::int64_t> material = f.read_int("/elements/material", dims);
  if (dims.size() != 1 || dims[0] != n) damaged(path, "/elements/material must be [N]");
  d.material.assign(material.begin(), material.end());

  const std::vector<std::int64_t> pairs = f.read_int("/bonds/pairs", dims);
  if (dims.size() != 2 || dims[1] != 2) damaged(path, "/bonds/pairs must be [M,2]");
  const std::size_t m = dims[0];
  d.bonds.length = f.read_double("/bonds/length", dims);
  if (dims.size() != 1 || dims[0] != m) damaged(path, "/bonds/length must be [M]");
  d.bonds.first.resize(m);
  d.bonds.second.resize(m);
  for (std::size_t b = 0; b < m; ++b) {
    d.bonds.first[b] = static_cast<index_t>(pairs[2 * b]);
    d.bonds.second[b] = static_cast<index_t>(pairs[2 * b + 1]);
  }

  for (std::size_t k = 0; f.exists("/materials/" + std::to_string(k)); ++k) {
    const std::string group = "/materials/" + std::to_string(k);
    Material mat;
    mat.name = f.read_attribute_string(group, "name");
    // Files written before a property existed lack it: not set.
    for (const auto& field : material_properties)
      mat.*field.member = f.has_attribute(group, field.key) ? f.read_attribute_double(group, field.key) : Material::unset;
    d.materials.push_back(mat);
  }
  if (f.exists("/packing")) {
    const std::string names = f.read_attribute_string("/packing", "figures");
    std::size_t pos = 0;
    while (pos < names.size()) {
      const std::size_t comma = std::min(names.find(',', pos), names.size());
      const std::string name = names.substr(pos, comma - pos);
      d.figures.emplace_back(name, f.read_attribute_double("/packing", name));
      pos = comma + 1;
    }
  }
  d.bond_tolerance = f.read_attribute_double("/", "bond_tolerance");
  d.container_bounds = {vec3_attribute(f, "container_min"), vec3_attribute(f, "container_max")};
  d.container_volume = f.read_attribute_double("/", "container_volume");
  try {
    d.check_consistent();
    for (const Material& mat : d.materials) mat.validate();
    d.bonds.build_adjacency(n);
  } catch (const InputError& e) {
    damaged(path, e.what());
  }
  return d;
}

}  // namespace ohm
