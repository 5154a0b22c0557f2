#pragma once
// Checkpoints: a scene written so that a run continues from it with the same
// bits as if it had never stopped (sim:checkpoint, ohm.restart).
//
// A checkpoint is a state file (state_file.h: the domain and the fields, so
// ohm.load and ParaView read it) plus a group /checkpoint holding what the
// state file leaves out and a run depends on:
//   /checkpoint              attributes format = "ohmdem-checkpoint",
//                            format_version, time, electric, thermal (0/1)
//   /checkpoint/electric     attributes solver, tolerance, max_iterations,
//                            floating, resolve_tolerance, surface_model;
//                            surfaces [k,3] (n, alpha, fv) for the table model,
//                            voronoi/{element, volume_fraction, bond,
//                            first_fraction} for the Laguerre one;
//                            potentials/<k>, currents/<k> (elements + name,
//                            value), emfs/<k> (bonds + value);
//     .../solution           the last solution whole (potential, current,
//                            voltage_drop, electrode_current,
//                            injected_potential, floating_ids, its scalars):
//                            the Joule power and the next warm start use it;
//     .../solved_temperature the temperatures its network was built at
//   /checkpoint/thermal      attributes initial, eta, stepping, solver,
//                            tolerance, surface_model, heat_in; surfaces;
//                            fixed/<k>, fluxes/<k>; temperature [N]
//   /checkpoint/mechanics    attributes young, radius_ratio, poisson,
//                            strength, damping, length_tolerance, contacts,
//                            solved_broken; loads/<k> (elements, name, kind,
//                            value[3]), sensors/<k>; network_x/y/z and
//                            solved_length (where the networks were built);
//                            loop/ the loop's whole state
//                            (BondedMechanics::Snapshot: positions,
//                            velocities, orientations, loads, rest lengths,
//                            driven and intact flags, the contact list's
//                            positions, time)
// With electric, /checkpoint/electric/network keeps the network as solved
// (with mechanics it was built on the deformed body, not the stored one).
// Every double is stored as float64, so each value comes back bit for bit;
// the networks are rebuilt from them by the same code, hence the same bits.
// The file is written through a temporary and renamed (a failed checkpoint
// never replaces a good one); on several ranks rank 0 writes it.
#include <string>

#include "scene/scene.h"

namespace ohm {

inline constexpr const char* checkpoint_format = "ohmdem-checkpoint";
inline constexpr double checkpoint_format_version = 1;

void save_checkpoint(Scene& s, const std::string& path);  // collective, as save_scene

// The scene of a checkpoint: its domain, models, settings, conditions and
// state. The solver settings are not bound to any ranks (the caller sets
// their communicator). Throws FileError naming the file and what is wrong
// (not HDF5, a state file that is not a checkpoint, missing or damaged data).
Scene load_checkpoint(const std::string& path);

}  // namespace ohm
