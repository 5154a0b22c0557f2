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
  f.attribute(g, "contact_resistance", e.contact_resistance ? 1.0 : 0.0);
  f.attribute(g, "contacts", static_cast<double>(e.contacts));
  if (e.network) {  // as solved (with mechanics it was built on the deformed body: kept, not rebuilt)
    const std::string n = g + "/network";
    for (const auto& [name, v] : {std::pair{"surface", &e.network->surface},
                                  std::pair{"volume_fraction", &e.network->volume_fraction},
                                  std::pair{"bond_surface", &e.network->bond_surface},
                                  std::pair{"conductance", &e.network->conductance},
                                  std::pair{"first_share", &e.network->first_share},
                                  std::pair{"resistivity", &e.network->resistivity}})
      f.write(n + "/" + name, *v, {v->size()});
  }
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
  f.attribute(s, "relaxation", r.report.relaxation);
  f.attribute(s, "residual_floor", r.report.residual_floor);
  f.attribute(s, "restarts", static_cast<double>(r.report.restarts));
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

void write_mechanics(h5::File& f, const MechanicsModel& m) {
  const std::string g = "/checkpoint/mechanics";
  f.create_group(g);
  const MechanicsSettings& st = m.settings;
  f.attribute(g, "young", st.beams.young);
  f.attribute(g, "radius_ratio", st.beams.radius_ratio);
  f.attribute(g, "poisson", st.beams.poisson);
  f.attribute(g, "strength", st.beams.strength);
  f.attribute(g, "damping", st.damping);
  f.attribute(g, "length_tolerance", st.length_tolerance);
  f.attribute(g, "contacts", st.contacts ? 1.0 : 0.0);
  f.attribute(g, "solved_broken", static_cast<double>(m.solved_broken));
  f.attribute(g, "conduction_pending_steps", static_cast<double>(m.conduction_pending.steps));
  f.attribute(g, "conduction_pending_time", m.conduction_pending.time);
  f.create_group(g + "/loads");
  for (std::size_t k = 0; k < m.loads.size(); ++k) {
    const std::string c = g + "/loads/" + std::to_string(k);
    write_indices(f, c + "/elements", m.loads[k].elements);
    f.attribute(c, "name", m.loads[k].name);
    f.attribute(c, "kind", static_cast<double>(static_cast<int>(m.loads[k].kind)));
    f.attribute(c, "value", std::vector<double>{m.loads[k].value.x(), m.loads[k].value.y(), m.loads[k].value.z()});
  }
  f.create_group(g + "/sensors");
  for (std::size_t k = 0; k < m.sensors.size(); ++k) {
    const std::string c = g + "/sensors/" + std::to_string(k);
    write_indices(f, c + "/elements", m.sensors[k].elements);
    f.attribute(c, "name", m.sensors[k].name);
  }
  auto vector = [&](const std::string& name, const std::vector<double>& v) { f.write(g + "/" + name, v, {v.size()}); };
  // Where the networks were built: empty before the first.
  const Domain* built = m.network_geometry.get();
  const std::vector<double> none;
  vector("network_x", built ? built->x : none), vector("network_y", built ? built->y : none);
  vector("network_z", built ? built->z : none), vector("solved_length", built ? built->bonds.length : none);
  BondedMechanics::Snapshot state = m.loop->snapshot();
  for (const auto& [name, v] : state.element_arrays()) vector("loop/" + std::string(name), *v);
  vector("loop/rest_length", state.rest_length);
  vector("loop/list_x", state.list_x), vector("loop/list_y", state.list_y), vector("loop/list_z", state.list_z);
  const std::string l = "loop/";
  auto flags = [&](const std::string& name, const std::vector<std::uint8_t>& v) {
    f.write(g + "/" + name, std::vector<std::int32_t>(v.begin(), v.end()), {v.size()});
  };
  flags(l + "driven", state.driven);
  flags(l + "intact", state.intact);
  f.attribute(g + "/loop", "time", state.time);
  f.attribute(g + "/loop", "contacts", state.contacts ? 1.0 : 0.0);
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
  // 0/1 flags stored as int32.
  std::vector<std::uint8_t> flags(const std::string& name, std::size_t expected_size) const {
    std::vector<hsize_t> dims;
    const std::vector<std::int64_t> v = f_.read_int(name, dims);
    check_size(name, dims, v.size(), expected_size);
    std::vector<std::uint8_t> out(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] != 0 && v[k] != 1) damaged(path_, name + " holds " + std::to_string(v[k]) + ", not 0 or 1");
      out[k] = static_cast<std::uint8_t>(v[k]);
    }
    return out;
  }
  double number(const std::string& object, const std::string& name) const {
    return f_.read_attribute_double(object, name);
  }
  double number(const std::string& object, const std::string& name, double fallback) const {
    return f_.has_attribute(object, name) ? f_.read_attribute_double(object, name) : fallback;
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
  e.contact_resistance = in.number(g, "contact_resistance", 0.0) != 0;
  e.contacts = static_cast<std::size_t>(in.number(g, "contacts", 0.0));
  if (in.file().exists(g + "/network")) {
    const std::string w = g + "/network/";
    ElectricalNetwork net;
    net.surface = in.doubles(w + "surface", n);
    net.volume_fraction = in.doubles(w + "volume_fraction", n);
    net.bond_surface = in.doubles(w + "bond_surface", m);
    net.conductance = in.doubles(w + "conductance", m);
    net.first_share = in.doubles(w + "first_share", m);
    net.resistivity = in.doubles(w + "resistivity", n);
    e.network = std::move(net);
  }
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
  r.report.relaxation = in.number(s, "relaxation", 0.0);  // absent from checkpoints before 2026-12-17
  r.report.residual_floor = in.number(s, "residual_floor", 0.0);  // these two absent from older checkpoints
  r.report.restarts = static_cast<int>(in.number(s, "restarts", 0.0));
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

MechanicsModel read_mechanics(const Reader& in, const Domain& d) {
  const std::string g = "/checkpoint/mechanics";
  const std::size_t n = d.count(), m = d.bond_count();
  MechanicsSettings st;
  st.beams.young = in.number(g, "young");
  st.beams.radius_ratio = in.number(g, "radius_ratio");
  st.beams.poisson = in.number(g, "poisson");
  st.beams.strength = in.number(g, "strength");
  st.damping = in.number(g, "damping");
  st.length_tolerance = in.number(g, "length_tolerance");
  st.contacts = in.number(g, "contacts") != 0;
  MechanicsModel model(d, st);
  model.solved_broken = static_cast<std::size_t>(in.number(g, "solved_broken"));
  model.conduction_pending.steps = static_cast<std::size_t>(in.number(g, "conduction_pending_steps"));
  model.conduction_pending.time = in.number(g, "conduction_pending_time");
  // The loads' effects (driven flags, velocities, applied forces) are in the loop's state.
  for (std::size_t k = 0, count = in.count(g + "/loads"); k < count; ++k) {
    const std::string c = g + "/loads/" + std::to_string(k);
    MechanicalLoad load;
    load.elements = in.indices(c + "/elements", n);
    load.name = in.text(c, "name");
    const double kind = in.number(c, "kind");
    if (kind != 0 && kind != 1 && kind != 2) damaged(in.path(), c + ": unknown load kind");
    load.kind = static_cast<MechanicalLoad::Kind>(static_cast<int>(kind));
    const std::vector<double> v = in.file().read_attribute_doubles(c, "value");
    if (v.size() != 3) damaged(in.path(), c + ": value must hold 3 numbers");
    load.value = Vec3(v[0], v[1], v[2]);
    model.loads.push_back(std::move(load));
  }
  for (std::size_t k = 0, count = in.count(g + "/sensors"); k < count; ++k) {
    const std::string c = g + "/sensors/" + std::to_string(k);
    model.sensors.push_back({in.text(c, "name"), in.indices(c + "/elements", n)});
  }
  std::vector<double> length = in.doubles(g + "/solved_length");
  if (!length.empty()) {
    if (length.size() != m) damaged(in.path(), g + "/solved_length must be empty or hold one value per bond");
    auto built = std::make_shared<Domain>(d);
    built->x = in.doubles(g + "/network_x", n);
    built->y = in.doubles(g + "/network_y", n);
    built->z = in.doubles(g + "/network_z", n);
    built->bonds.length = std::move(length);
    model.network_geometry = std::move(built);
  }
  BondedMechanics::Snapshot state;
  const std::string l = g + "/loop/";
  const bool contacts = in.number(g + "/loop", "contacts") != 0;
  for (const auto& [name, v] : state.element_arrays()) *v = in.doubles(l + name, n);
  state.rest_length = in.doubles(l + "rest_length", m);
  if (contacts) {
    state.list_x = in.doubles(l + "list_x", n);
    state.list_y = in.doubles(l + "list_y", n);
    state.list_z = in.doubles(l + "list_z", n);
  }
  state.driven = in.flags(l + "driven", n);
  state.intact = in.flags(l + "intact", m);
  state.time = in.number(g + "/loop", "time");
  state.contacts = contacts;
  model.loop->restore(std::move(state));
  return model;
}

}  // namespace

void save_checkpoint(Scene& s, const std::string& path) {
  const WholeElectricFields whole(s, GatherTo::first_rank);
  Communicator::world().on_first_rank([&] {
    write_scene_file(s, path, [&](h5::File& f) {
      f.create_group("/checkpoint");
      f.attribute("/checkpoint", "format", std::string(checkpoint_format));
      f.attribute("/checkpoint", "format_version", checkpoint_format_version);
      f.attribute("/checkpoint", "time", s.time);
      f.attribute("/checkpoint", "electric", s.electric ? 1.0 : 0.0);
      f.attribute("/checkpoint", "thermal", s.thermal ? 1.0 : 0.0);
      f.attribute("/checkpoint", "mechanics", s.mechanics ? 1.0 : 0.0);
      if (s.electric) write_electric(f, *s.electric);
      if (s.thermal) write_thermal(f, *s.thermal);
      if (s.mechanics) write_mechanics(f, *s.mechanics);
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
    if (in.number("/checkpoint", "mechanics", 0.0) != 0) s.mechanics.emplace(read_mechanics(in, *s.domain));
  } catch (const InputError& e) {  // a setting no scene could have had
    damaged(path, e.what());
  }
  // The network of the last solve, rebuilt as solve_electric built it (at
  // the temperatures it was solved at): the Joule power uses it.
  // (Files from before the network was kept.)
  if (s.electric && s.electric->solution && !s.electric->network)
    s.electric->network = build_network(*s.domain, *s.electric->surfaces,
                                        s.thermal ? &s.electric->solved_temperature : nullptr);
  return s;
}

}  // namespace ohm
