#include "scene/scene.h"

#include <algorithm>
#include <utility>

#include "core/error.h"
#include "core/fingerprint.h"
#include "electric/contact_resistance.h"
#include "electric/joule_heating.h"

namespace ohm {

namespace {
// What must be the same on every rank before the ranks solve on their
// shares. A rank that differs (other arguments, another script) would cut a
// share that fits no other, or hold other sets to sum over; every rank is
// refused instead. The geometry (element count, positions, radii, bonds)
// cannot change without mechanics, so it is checked when the share is cut;
// materials and conditions can, so they are checked at every use.
std::uint64_t geometry_fingerprint(const Domain& d) {
  Fingerprint f;
  f.mix(d.count());
  f.mix(d.bond_count());
  for (const std::vector<double>* v : {&d.x, &d.y, &d.z, &d.radius}) f.doubles(*v);
  for (std::size_t b = 0; b < d.bond_count(); ++b)
    f.mix(static_cast<std::uint64_t>(d.bonds.first[b]) << 32 | static_cast<std::uint32_t>(d.bonds.second[b]));
  return f.value();
}

std::uint64_t materials_and_conditions_fingerprint(const Scene& s) {
  Fingerprint f;
  // A domain held as shares came from rank 0 and d:set_material reaches
  // every share: only the materials and the conditions a script gives can differ.
  if (!s.on_held_shares())
    for (std::int32_t m : s.domain->material) f.mix(static_cast<std::uint64_t>(m));
  for (const Material& m : s.materials()) f.doubles({m.resistivity, m.resistivity_coefficient});
  auto condition = [&f](const std::vector<index_t>& set, double value) {
    f.set(set);
    f.number(value);
  };
  if (s.electric) {
    const ElectricalConditions& bc = s.electric->conditions;
    for (const std::size_t k : {bc.potentials.size(), bc.currents.size(), bc.emfs.size()}) f.mix(k);
    for (const PotentialCondition& p : bc.potentials) {
      condition(p.elements, p.value);
      f.doubles(p.contact);
    }
    for (const CurrentCondition& c : bc.currents) condition(c.elements, c.value);
    for (const EmfCondition& m : bc.emfs) condition(m.bonds, m.value);
  }
  if (s.thermal) {
    const ThermalConditions& bc = s.thermal->conditions;
    for (const std::size_t k : {bc.fixed.size(), bc.fluxes.size()}) f.mix(k);
    for (const TemperatureCondition& c : bc.fixed) condition(c.elements, c.value);
    for (const HeatFluxCondition& c : bc.fluxes) condition(c.elements, c.value);
  }
  return f.value();
}

constexpr const char* disagreement =
    "the network: its domain (element count, positions, radii, materials, bonds) or its conditions' element sets "
    "and values";

// Under mpirun: each rank builds the network on its share of the domain and
// the ranks solve it together (parallel/subdomain.h; with cg the one-rank
// bits); network and solution stay the share's.
void solve_on_shares(std::shared_ptr<Subdomain> on, ElectricModel& e, const std::vector<double>* temperature) {
  const Communicator& ranks = e.settings.solver.ranks();
  const Subdomain& share = *on;
  // Warm start: the last potentials, this share's, or the whole domain's (a
  // checkpoint's); none if they were another share's.
  std::vector<double> start, T;
  const std::vector<double>* warm = nullptr;
  if (e.solution && !e.share) warm = &(start = share_element_field(share, e.solution->potential));
  else if (e.solution && e.share == on) warm = &e.solution->potential;
  if (temperature) T = share_element_field(share, *temperature);
  // Kept only once solved, so that a failed solve leaves the model as it was.
  ElectricalNetwork net = build_network(share.domain, *e.surfaces, temperature ? &T : nullptr);
  ElectricSolution solution = ohm::solve_electric(share, net, e.conditions, e.settings, ranks, warm);
  e.network = std::move(net);
  e.solution = std::move(solution);
  e.share = std::move(on);
}
}  // namespace

const ElectricSolution& Scene::solve_electric() {
  if (!electric) throw InputError("the scene has no electric model (add electric = {...} to ohm.scene)");
  ElectricModel& e = *electric;
  // Rebuilt at every solve (O(bonds), cheap next to the solve), so a
  // material changed by d:set_material since the last solve is seen.
  if (thermal) e.solved_temperature = temperature();
  const std::vector<double>* temperature = thermal ? &e.solved_temperature : nullptr;
  const std::vector<double>* start = e.solution ? &e.solution->potential : nullptr;  // read before reassigned
  if (std::shared_ptr<Subdomain> on = rank_share()) {
    solve_on_shares(std::move(on), e, temperature);
    return *e.solution;
  }
  e.share = nullptr;
  if (!mechanics) {
    e.network = build_network(*domain, *e.surfaces, temperature);
    e.solution = ohm::solve_electric(*domain, *e.network, e.conditions, e.kept_settings(), start);
    return *e.solution;
  }
  // On the deformed body, without its broken bonds, through its contacts.
  mechanics->note_network_built(*domain);
  const Domain& geometry = conducting_geometry();
  e.network = build_network(geometry, *e.surfaces, temperature);
  cut_broken_bonds(*mechanics->loop, e.network->conductance);
  std::vector<TouchingPair> touching;
  if (e.contact_resistance)
    for (const BondedMechanics::Contact& c : mechanics->loop->touching()) touching.push_back({c.first, c.second, c.overlap});
  e.contacts = touching.size();
  if (touching.empty()) {
    e.solution = ohm::solve_electric(*domain, *e.network, e.conditions, e.kept_settings(), start);
    return *e.solution;
  }
  const ContactNetwork joined = with_contacts(geometry, *e.network, touching);
  e.solution = ohm::solve_electric(joined.domain, joined.network, e.conditions, e.kept_settings(), start);
  fold_contacts(joined, touching, *e.solution, domain->bond_count());
  return *e.solution;
}

bool Scene::electric_stale(bool geometry_checked) {
  if (!electric || !electric->solution) return true;
  if (mechanics && !geometry_checked && mechanics->network_changed()) return true;
  if (mechanics && electric->contact_resistance && mechanics->loop->touching_count() != electric->contacts) return true;
  if (!thermal || electric->solved_temperature.size() != element_count()) return false;
  if (on_held_shares()) {  // each rank looks at its share; the largest change over all
    const Subdomain& on = *held->share();
    const double change = resistivity_change(on.domain, share_element_field(on, electric->solved_temperature),
                                             share_element_field(on, temperature()));
    return ranks().largest(change) > electric->resolve_tolerance;
  }
  return resistivity_change(*domain, electric->solved_temperature, temperature()) > electric->resolve_tolerance;
}

std::vector<double> Scene::joule_power(const Subdomain* on) {
  if (!electric) return {};
  if (!electric->solution) solve_electric();
  const ElectricModel& e = *electric;
  const double eta = thermal ? thermal->settings.eta : 1.0;
  if (!e.share) {  // solved on the whole domain (or read from a checkpoint)
    std::vector<double> power = ohm::joule_power(*domain, *e.network, *e.solution, eta);
    return on ? share_element_field(*on, power) : power;
  }
  // Each rank's own elements have all their bonds in its share: right there
  // (a ghost's is not: it lacks the bonds its owner holds).
  std::vector<double> power = ohm::joule_power(e.share->domain, *e.network, *e.solution, eta);
  if (on == e.share.get()) return power;
  power = whole_element_field(*e.share, power, e.settings.solver.ranks());
  return on ? share_element_field(*on, power) : power;
}

const Communicator& Scene::ranks() const {
  if (electric) return electric->settings.solver.ranks();
  if (thermal) return thermal->settings.solver.ranks();
  return Communicator::self();
}

std::size_t Scene::element_count() const { return held ? held->count() : domain->count(); }

std::size_t Scene::bond_count() const { return held ? held->bond_count() : domain->bond_count(); }

const std::vector<Material>& Scene::materials() const { return held ? held->materials() : domain->materials; }

std::shared_ptr<Subdomain> Scene::rank_share() {
  const Communicator& on = ranks();
  if (mechanics || !on.distributed()) return nullptr;
  if (on_held_shares()) {  // cut by rank 0; d:set_material reaches it
    held->share()->require_rank(on.rank(), on.size(), "the scene's share");
    on.check_same(materials_and_conditions_fingerprint(*this), disagreement);
    return held->share();
  }
  const Domain& whole = *domain;
  if (!share || share->partition.start.back() != whole.count() || share->whole_bonds != whole.bond_count() ||
      share->partition.ranks() != on.size()) {
    on.check_same(geometry_fingerprint(whole), disagreement);
    share = std::make_shared<Subdomain>(extract_subdomain(whole, on.partition(whole.count()), on.rank()));
  }
  on.check_same(materials_and_conditions_fingerprint(*this), disagreement);
  Domain& d = share->domain;
  for (std::size_t l = 0; l < share->element.size(); ++l) d.material[l] = whole.material[share->element[l]];
  d.materials = whole.materials;
  return share;
}

namespace {
// The value of a whole-domain element or bond on every rank, solved on the
// shares: sent by the rank that owns it (the owner of the element, of a
// bond's first element), where it is entry `local`.
double sent_by_owner(const ElectricModel& e, const std::vector<double>& values, int owner, std::int64_t local) {
  const Communicator& ranks = e.settings.solver.ranks();
  return ranks.sent_by(owner, ranks.rank() == owner ? values[static_cast<std::size_t>(local)] : 0.0);
}

// The rank that owns bond b (the owner of its first element), found by the
// ranks that hold it: a rank holds only its own bonds' ends.
int bond_owner(const Subdomain& share, const Communicator& ranks, index_t b) {
  const std::int64_t l = share.local_bond(b);
  const int here = l < 0 ? -1 : share.partition.owner(static_cast<std::size_t>(
                                    share.element[static_cast<std::size_t>(share.domain.bonds.first[l])]));
  return static_cast<int>(ranks.largest(here));
}

const ElectricModel& solved(const std::optional<ElectricModel>& e, const char* what) {
  if (!e) throw InputError(std::string(what) + ": the scene has no electric model (add electric = {...})");
  if (!e->solution) throw InputError(std::string(what) + ": nothing solved yet (call sim:solve() first)");
  return *e;
}

void check_index(std::int64_t k, std::size_t size, const char* what, const char* index) {
  if (k < 0 || static_cast<std::size_t>(k) >= size)
    throw InputError(std::string(what) + ": " + index + " " + std::to_string(k) + " does not exist (there are " +
                     std::to_string(size) + ")");
}
}  // namespace

double Scene::potential_at(index_t i) const {
  const ElectricModel& e = solved(electric, "sim:potential_at");
  check_index(i, element_count(), "sim:potential_at", "element");
  const auto g = static_cast<std::size_t>(i);
  if (!e.share) return e.solution->potential[g];
  return sent_by_owner(e, e.solution->potential, e.share->partition.owner(g), e.share->local(i));
}

double Scene::bond_current(index_t b) const {
  const ElectricModel& e = solved(electric, "sim:bond_current");
  check_index(b, bond_count(), "sim:bond_current", "bond");
  const auto g = static_cast<std::size_t>(b);
  if (!e.share) return e.solution->current[g];
  return sent_by_owner(e, e.solution->current, bond_owner(*e.share, e.settings.solver.ranks(), b),
                       e.share->local_bond(b));
}

WholeElectricFields::WholeElectricFields(Scene& s, GatherTo to) {
  if (!s.electric || !s.electric->share) return;
  ElectricModel& e = *s.electric;
  const Subdomain& share = *e.share;
  const Communicator& ranks = e.settings.solver.ranks();
  auto elements = [&](const std::vector<double>& v) { return whole_element_field(share, v, ranks, to); };
  auto bonds = [&](const std::vector<double>& v) { return whole_bond_field(share, v, ranks, to); };
  ElectricalNetwork net;
  net.surface = elements(e.network->surface);
  net.volume_fraction = elements(e.network->volume_fraction);
  net.resistivity = elements(e.network->resistivity);
  net.bond_surface = bonds(e.network->bond_surface);
  net.conductance = bonds(e.network->conductance);
  net.first_share = bonds(e.network->first_share);
  std::optional<ElectricSolution> whole;
  if (e.solution) {
    whole = *e.solution;  // the whole domain's figures, and the share's fields until replaced
    whole->potential = elements(e.solution->potential);
    whole->current = bonds(e.solution->current);
    whole->voltage_drop = bonds(e.solution->voltage_drop);
    // Decided by the conditions, alike on every rank (a share may hold no element).
    const bool faces = std::any_of(e.conditions.potentials.begin(), e.conditions.potentials.end(),
                                   [](const PotentialCondition& p) { return !p.held(); });
    if (faces) whole->contact_power = elements(e.solution->contact_power);
  }
  // Swapped in only once everything is gathered.
  model_ = &e;
  share_ = std::move(e.share);
  network_ = std::exchange(e.network, std::move(net));
  solution_ = std::exchange(e.solution, std::move(whole));
}

WholeElectricFields::~WholeElectricFields() {
  if (!model_) return;
  model_->share = std::move(share_);
  model_->network = std::move(network_);
  model_->solution = std::move(solution_);
}

HeatConduction Scene::heat_conduction() const {
  return HeatConduction(*domain, thermal_network(), thermal->conditions);
}

ThermalNetwork Scene::thermal_network() const {
  if (!thermal) throw InputError("the scene has no thermal model (add thermal = {...} to ohm.scene)");
  if (!mechanics) return build_thermal_network(*domain, *thermal->surfaces);
  ThermalNetwork net = build_thermal_network(conducting_geometry(), *thermal->surfaces);
  cut_broken_bonds(*mechanics->loop, net.conductance);
  return net;
}

const Domain& Scene::conducting_geometry() const {
  return mechanics && mechanics->network_geometry ? *mechanics->network_geometry : *domain;
}

std::vector<double>& Scene::temperature() {
  if (!thermal) throw InputError("the scene has no thermal model (add thermal = {...} to ohm.scene)");
  std::vector<double>& T = thermal->temperature;
  if (T.size() != element_count()) {
    T.assign(element_count(), thermal->settings.initial);
    for (const TemperatureCondition& c : thermal->conditions.fixed)
      for (index_t i : c.elements)
        if (i >= 0 && static_cast<std::size_t>(i) < T.size()) T[i] = c.value;
  }
  return T;
}

}  // namespace ohm
