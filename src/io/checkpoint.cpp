#include "io/checkpoint.h"

#include <cmath>
#include <memory>

#include "core/error.h"
#include "electric/voronoi_surfaces.h"
#include "io/hdf5_file.h"
#include "io/state_file.h"
#include "parallel/communicator.h"

namespace ohm {

namespace {

[[noreturn]] void damaged(const std::string& path, const std::string& what) {
  throw FileError(path + ": not a valid ohmdem checkpoint: " + what);
}

// --- writing -----------------------------------------------------------------

void write_indices(h5::File& f, const std::string& name, const std::vector<index_t>& v) {
  f.write(name, std::vector<std::int64_t>(v.begin(), v.end()), {v.size()});
}

// Potentials, currents, fixed temperatures, fluxes: a named set and a value each.
template <class Condition>
void write_set_conditions(h5::File& f, const std::string& group, const std::vector<Condition>& list) {
  f.create_group(group);  // present even when empty: the reader counts its members
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string g = group + "/" + std::to_string(k);
    write_indices(f, g + "/elements", list[k].elements);
    f.attribute(g, "name", list[k].name);
    f.attribute(g, "value", list[k].value);
  }
}

void write_surfaces(h5::File& f, const std::string& group, const SurfaceModel& model) {
  f.attribute(group, "surface_model", model.name());
  // The table model is defined by its rows (a scene may give its own).
  if (const auto* table = dynamic_cast<const TableSurfaces*>(&model)) {
    std::vector<double> rows;
    for (const SurfaceRow& r : table->rows()) rows.insert(rows.end(), {r.n, r.alpha, r.fv});
    f.write(group + "/surfaces", rows, {table->rows().size(), 3});
  }
  // The Laguerre model by its fields: the domain keeps no container shape
  // to tessellate again, and the same numbers give the same networks.
  if (const auto* voronoi = dynamic_cast<const VoronoiSurfaces*>(&model)) {
    const SurfaceFields& v = voronoi->fields();
    const std::string c = group + "/voronoi";
    f.write(c + "/element", v.element, {v.element.size()});
    f.write(c + "/volume_fraction", v.volume_fraction, {v.volume_fraction.size()});
    f.write(c + "/bond", v.bond, {v.bond.size()});
    f.write(c + "/first_fraction", v.first_fraction, {v.first_fraction.size()});
    f.write(c + "/box_face_area", voronoi->box_face_area(), {voronoi->box_face_area().size()});
    const VoronoiStatistics& st = voronoi->statistics();
    f.attribute(c, "seconds", st.seconds);
    f.attribute(c, "cell_volume", st.cell_volume);
    f.attribute(c, "container_volume", st.container_volume);
    f.attribute(c, "contact_face_share", st.contact_face_share);
    f.attribute(c, "contact_bonds_without_face", static_cast<double>(st.contact_bonds_without_face));
  }
}

void write_solver(h5::File& f, const std::string& group, const SolverSettings& s) {
  f.attribute(group, "solver", s.name);
  f.attribute(group, "tolerance", s.tolerance);
  f.attribute(group, "max_iterations", static_cast<double>(s.max_iterations));
}

void write_electric(h5::File& f, const ElectricModel& e) {
  const std::string g = "/checkpoint/electric";
  f.create_group(g);
  write_solver(f, g, e.settings.solver);
  f.attribute(g, "floating", std::string(e.settings.floating == FloatingPolicy::drop ? "drop" : "error"));
  f.attribute(g, "resolve_tolerance", e.resolve_tolerance);
  write_surfaces(f, g, *e.surfaces);
  write_set_conditions(f, g + "/potentials", e.conditions.potentials);
  for (std::size_t k = 0; k < e.conditions.potentials.size(); ++k)  // face electrodes: A_i / h_i
    if (!e.conditions.potentials[k].held())
      f.write(g + "/potentials/" + std::to_string(k) + "/contact", e.conditions.potentials[k].contact,
              {e.conditions.potentials[k].contact.size()});
  write_set_conditions(f, g + "/currents", e.conditions.currents);
  f.create_group(g + "/emfs");
  for (std::size_t k = 0; k < e.conditions.emfs.size(); ++k) {
    const std::string c = g + "/emfs/" + std::to_string(k);
    write_indices(f, c + "/bonds", e.conditions.emfs[k].bonds);
    f.attribute(c, "value", e.conditions.emfs[k].value);
  }
  f.write(g + "/solved_temperature", e.solved_temperature, {e.solved_temperature.size()});
  if (!e.solution) return;
  const ElectricSolution& r = *e.solution;
  const std::string s = g + "/solution";
  auto vector = [&](const char* name, const std::vector<double>& v) { f.write(s + "/" + name, v, {v.size()}); };
  vector("potential", r.potential);
  vector("current", r.current);
  vector("voltage_drop", r.voltage_drop);
  vector("electrode_current", r.electrode_current);
  vector("injected_potential", r.injected_potential);
  vector("contact_power", r.contact_power);
  write_indices(f, s + "/floating_ids", r.floating_ids);
  f.attribute(s, "resistance", r.resistance);
  f.attribute(s, "open_circuit", r.open_circuit ? 1.0 : 0.0);
  f.attribute(s, "kirchhoff_residual", r.kirchhoff_residual);
  f.attribute(s, "refinements", static_cast<double>(r.refinements));
  f.attribute(s, "floating_components", static_cast<double>(r.floating_components));
  f.attribute(s, "floating_elements", static_cast<double>(r.floating_elements));
  f.attribute(s, "floating_message", r.floating_message);
  f.attribute(s, "solver", r.report.solver);
  f.attribute(s, "converged", r.report.converged ? 1.0 : 0.0);
  f.attribute(s, "iterations", static_cast<double>(r.report.iterations));
  f.attribute(s, "residual", r.report.residual);
  f.attribute(s, "seconds", r.report.seconds);
  f.attribute(s, "setup_seconds", r.report.setup_seconds);
}

void write_thermal(h5::File& f, const ThermalModel& m) {
  const std::string g = "/checkpoint/thermal";
  f.create_group(g);
  write_solver(f, g, m.settings.solver);
  f.attribute(g, "initial", m.settings.initial);
  f.attribute(g, "eta", m.settings.eta);
  f.attribute(g, "stepping", std::string(stepping_name(m.settings.stepping)));
  f.attribute(g, "heat_in", m.heat_in);
  write_surfaces(f, g, *m.surfaces);
  write_set_conditions(f, g + "/fixed", m.conditions.fixed);
  write_set_conditions(f, g + "/fluxes", m.conditions.fluxes);
  f.write(g + "/temperature", m.temperature, {m.temperature.size()});
}

// --- reading -----------------------------------------------------------------

class Reader {
 public:
  explicit Reader(const std::string& path) : f_(h5::File::open_read(path)), path_(path) {}
  const h5::File& file() const { return f_; }

  std::vector<double> doubles(const std::string& name, std::size_t expected_size = npos) const {
    std::vector<hsize_t> dims;
    std::vector<double> v = f_.read_double(name, dims);
    check_size(name, dims, v.size(), expected_size);
    return v;
  }
  // Indices, each checked to lie in [0, limit).
  std::vector<index_t> indices(const std::string& name, std::size_t limit) const {
    std::vector<hsize_t> dims;
    const std::vector<std::int64_t> v = f_.read_int(name, dims);
    check_size(name, dims, v.size(), npos);
    std::vector<index_t> out(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= limit)
        damaged(path_, name + " holds index " + std::to_string(v[k]) + ", outside [0, " + std::to_string(limit) + ")");
      out[k] = static_cast<index_t>(v[k]);
    }
    return out;
  }
  double number(const std::string& object, const std::string& name) const {
    return f_.read_attribute_double(object, name);
  }
  std::string text(const std::string& object, const std::string& name) const {
    return f_.read_attribute_string(object, name);
  }
  // How many members <group>/0, <group>/1, ... there are.
  std::size_t count(const std::string& group) const {
    if (!f_.exists(group)) damaged(path_, "missing group " + group);
    std::size_t k = 0;
    while (f_.exists(group + "/" + std::to_string(k))) ++k;
    return k;
  }
  const std::string& path() const { return path_; }

 private:
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  void check_size(const std::string& name, const std::vector<hsize_t>& dims, std::size_t size,
                  std::size_t expected) const {
    if (dims.size() != 1) damaged(path_, name + " must be one-dimensional");
    if (expected != npos && size != expected)
      damaged(path_, name + " holds " + std::to_string(size) + " values, expected " + std::to_string(expected));
  }
  h5::File f_;
  std::string path_;
};

template <class Condition>
std::vector<Condition> read_set_conditions(const Reader& in, const std::string& group, std::size_t elements) {
  std::vector<Condition> list;
  for (std::size_t k = 0, n = in.count(group); k < n; ++k) {
    const std::string g = group + "/" + std::to_string(k);
    Condition c;
    c.name = in.text(g, "name");
    c.elements = in.indices(g + "/elements", elements);
    c.value = in.number(g, "value");
    list.push_back(std::move(c));
  }
  return list;
}

std::shared_ptr<const SurfaceModel> read_surfaces(const Reader& in, const std::string& group, const Domain& d) {
  const std::string model = in.text(group, "surface_model");
  if (model == "voronoi") {
    const std::string c = group + "/voronoi";
    SurfaceFields v;
    v.element = in.doubles(c + "/element", d.count());
    v.volume_fraction = in.doubles(c + "/volume_fraction", d.count());
    v.bond = in.doubles(c + "/bond", d.bond_count());
    v.first_fraction = in.doubles(c + "/first_fraction", d.bond_count());
    VoronoiStatistics st;
    st.seconds = in.number(c, "seconds");
    st.cell_volume = in.number(c, "cell_volume");
    st.container_volume = in.number(c, "container_volume");
    st.contact_face_share = in.number(c, "contact_face_share");
    st.contact_bonds_without_face = static_cast<std::size_t>(in.number(c, "contact_bonds_without_face"));
    return std::make_shared<VoronoiSurfaces>(std::move(v), in.doubles(c + "/box_face_area", 6 * d.count()), st);
  }
  if (model != "table") damaged(in.path(), group + ": unknown surface model '" + model + "'");
  std::vector<hsize_t> dims;
  const std::vector<double> v = in.file().read_double(group + "/surfaces", dims);
  if (dims.size() != 2 || dims[1] != 3) damaged(in.path(), group + "/surfaces must be [k,3]");
  std::vector<SurfaceRow> rows;
  for (std::size_t k = 0; k < dims[0]; ++k) rows.push_back({v[3 * k], v[3 * k + 1], v[3 * k + 2]});
  return std::make_shared<TableSurfaces>(std::move(rows));
}

SolverSettings read_solver(const Reader& in, const std::string& group) {
  SolverSettings s;
  s.name = in.text(group, "solver");
  s.tolerance = in.number(group, "tolerance");
  s.max_iterations = static_cast<int>(in.number(group, "max_iterations"));
  return s;
}

ElectricModel read_electric(const Reader& in, const Domain& d) {
  const std::string g = "/checkpoint/electric";
  const std::size_t n = d.count(), m = d.bond_count();
  ElectricModel e;
  e.settings.solver = read_solver(in, g);
  e.settings.floating = parse_floating_policy(in.text(g, "floating"));
  e.resolve_tolerance = in.number(g, "resolve_tolerance");
  e.surfaces = read_surfaces(in, g, d);
  e.conditions.potentials = read_set_conditions<PotentialCondition>(in, g + "/potentials", n);
  for (std::size_t k = 0; k < e.conditions.potentials.size(); ++k) {
    PotentialCondition& p = e.conditions.potentials[k];
    const std::string contact = g + "/potentials/" + std::to_string(k) + "/contact";
    if (in.file().exists(contact)) p.contact = in.doubles(contact, p.elements.size());
  }
  e.conditions.currents = read_set_conditions<CurrentCondition>(in, g + "/currents", n);
  for (std::size_t k = 0, count = in.count(g + "/emfs"); k < count; ++k) {
    const std::string c = g + "/emfs/" + std::to_string(k);
    e.conditions.emfs.push_back({in.indices(c + "/bonds", m), in.number(c, "value")});
  }
  e.solved_temperature = in.doubles(g + "/solved_temperature");
  if (!e.solved_temperature.empty() && e.solved_temperature.size() != n)
    damaged(in.path(), g + "/solved_temperature must be empty or hold one value per element");
  const std::string s = g + "/solution";
  if (!in.file().exists(s)) return e;
  ElectricSolution r;
  r.potential = in.doubles(s + "/potential", n);
  r.current = in.doubles(s + "/current", m);
  r.voltage_drop = in.doubles(s + "/voltage_drop", m);
  r.electrode_current = in.doubles(s + "/electrode_current", e.conditions.potentials.size());
  r.injected_potential = in.doubles(s + "/injected_potential", e.conditions.currents.size());
  r.contact_power = in.doubles(s + "/contact_power");
  if (!r.contact_power.empty() && r.contact_power.size() != n)
    damaged(in.path(), s + "/contact_power must be empty or hold one value per element");
  r.floating_ids = in.indices(s + "/floating_ids", n);
  r.resistance = in.number(s, "resistance");
  r.open_circuit = in.number(s, "open_circuit") != 0;
  r.kirchhoff_residual = in.number(s, "kirchhoff_residual");
  r.refinements = static_cast<int>(in.number(s, "refinements"));
  r.floating_components = static_cast<std::size_t>(in.number(s, "floating_components"));
  r.floating_elements = static_cast<std::size_t>(in.number(s, "floating_elements"));
  r.floating_message = in.text(s, "floating_message");
  r.report.solver = in.text(s, "solver");
  r.report.converged = in.number(s, "converged") != 0;
  r.report.iterations = static_cast<int>(in.number(s, "iterations"));
  r.report.residual = in.number(s, "residual");
  r.report.seconds = in.number(s, "seconds");
  r.report.setup_seconds = in.number(s, "setup_seconds");
  e.solution = std::move(r);
  return e;
}

ThermalModel read_thermal(const Reader& in, const Domain& d) {
  const std::string g = "/checkpoint/thermal";
  const std::size_t n = d.count();
  ThermalModel m;
  m.settings.solver = read_solver(in, g);
  m.settings.initial = in.number(g, "initial");
  m.settings.eta = in.number(g, "eta");
  m.settings.stepping = parse_stepping(in.text(g, "stepping"));
  m.heat_in = in.number(g, "heat_in");
  m.surfaces = read_surfaces(in, g, d);
  m.conditions.fixed = read_set_conditions<TemperatureCondition>(in, g + "/fixed", n);
  m.conditions.fluxes = read_set_conditions<HeatFluxCondition>(in, g + "/fluxes", n);
  m.temperature = in.doubles(g + "/temperature");
  if (!m.temperature.empty() && m.temperature.size() != n)
    damaged(in.path(), g + "/temperature must be empty or hold one value per element");
  return m;
}

}  // namespace

void save_checkpoint(const Scene& s, const std::string& path) {
  if (s.mechanics)
    throw InputError("sim:checkpoint: " + path + ": a scene with mechanics cannot be checkpointed yet (the loop's "
                     "velocities, orientations and broken bonds are not saved); use ohm.save for its state");
  Communicator::world().on_first_rank([&] {
    write_scene_file(s, path, [&](h5::File& f) {
      f.create_group("/checkpoint");
      f.attribute("/checkpoint", "format", std::string(checkpoint_format));
      f.attribute("/checkpoint", "format_version", checkpoint_format_version);
      f.attribute("/checkpoint", "time", s.time);
      f.attribute("/checkpoint", "electric", s.electric ? 1.0 : 0.0);
      f.attribute("/checkpoint", "thermal", s.thermal ? 1.0 : 0.0);
      if (s.electric) write_electric(f, *s.electric);
      if (s.thermal) write_thermal(f, *s.thermal);
    });
  });
}

Scene load_checkpoint(const std::string& path) {
  Scene s;
  s.domain = std::make_shared<Domain>(load_domain(path));  // checks the state-file part
  const Reader in(path);
  if (!in.file().has_attribute("/checkpoint", "format") ||
      in.text("/checkpoint", "format") != checkpoint_format)
    damaged(path, "it has no /checkpoint group (a state file from ohm.save? ohm.load reads those; "
                  "checkpoints come from sim:checkpoint or sim:run{checkpoint = ...})");
  if (in.number("/checkpoint", "format_version") > checkpoint_format_version)
    damaged(path, "it was written by a newer ohmdem");
  try {
    s.time = in.number("/checkpoint", "time");
    if (in.number("/checkpoint", "electric") != 0) s.electric = read_electric(in, *s.domain);
    if (in.number("/checkpoint", "thermal") != 0) s.thermal = read_thermal(in, *s.domain);
  } catch (const InputError& e) {  // a setting no scene could have had
    damaged(path, e.what());
  }
  // The network of the last solve, rebuilt as solve_electric built it (at
  // the temperatures it was solved at): the Joule power uses it.
  if (s.electric && s.electric->solution)
    s.electric->network = build_network(*s.domain, *s.electric->surfaces,
                                        s.thermal ? &s.electric->solved_temperature : nullptr);
  return s;
}

}  // namespace ohm
