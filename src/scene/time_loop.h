#pragma once
// The time loop (DESIGN 1.6): each step calls only the models the scene
// turned on, in this order:
//   1. mechanics: one velocity-Verlet step of the bonded loop (bonds may break)
//   2. electrical network: solved again, warm-started, only if it changed
//      (bonds broke, bond lengths or resistivities moved beyond their
//      tolerances)
//   3. Joule power from the potentials
//   4. heat conduction: one explicit or implicit step, and with mechanics
//      the beams' rest lengths from the new temperatures (thermal expansion)
// A scene without mechanics steps at its thermal step: the explicit limit
// or the scene's dt. With mechanics every step is a mechanical one (dt, or
// the loop's stable step) and heat conduction takes one step of k dt every
// k of them, k = min(10, max(1, floor(explicit limit / dt))) unless the run
// says (thermal_every): the thermal step stays within its own limit and
// costs 1/k of a conduction step per mechanical step, while the beams' rest
// lengths still change every few mechanical steps, not in jumps that would
// ring the structure (the explicit limit is often 10^5 mechanical steps).
// Conduction steps fall every k mechanical steps counted over the scene's
// runs, so temperatures lag the mechanics by at most k - 1 steps and a run
// cut into pieces (or continued from a checkpoint) takes the same steps.
#include <string>

#include "scene/run_record.h"
#include "scene/scene.h"

namespace ohm {

struct RunSettings {
  double duration = 0.0;     // s; or
  double end_time = 0.0;     // s: run from the scene's time to this one (0: use duration)
  // s; 0: the explicit limit (explicit), required for implicit; with
  // mechanics the mechanical step (0: the loop's stable step). When the
  // run spans a whole number of dt (to 1e-6 of a step) every step is dt
  // exactly, so a run cut into pieces of whole steps (or stopped at a
  // checkpoint and restarted) takes the same steps, bit for bit, as one run;
  // otherwise it takes equal steps of at most dt that end on the end time.
  double dt = 0.0;
  bool force_step = false;   // allow an explicit dt above the limit
  bool progress = true;      // a progress line on stderr for runs over 2 s
  std::string output;        // HDF5 time series (io/state_file.h), empty: none
  std::size_t every = 0;     // write every N steps (and the first and last); 0: first and last only
  // A checkpoint (io/checkpoint.h) written every N steps, after the last one,
  // and when a signal stops the run; empty: none.
  std::string checkpoint;
  std::size_t checkpoint_every = 0;  // 0: only after the last step and on a signal
  // With mechanics: a RunRecord row every N steps (and at the start and the
  // end); 0: as many steps as keep it near 10 000 rows.
  std::size_t record_every = 0;
  // With mechanics and thermal: heat conduction every N mechanical steps
  // (0: as above). Refused if N dt exceeds the explicit limit, unless forced.
  std::size_t thermal_every = 0;
};

struct RunReport {
  std::string plan;           // what the run said at its start
  std::size_t thermal_steps = 0, mechanical_steps = 0, electric_solves = 0, outputs = 0, checkpoints = 0;
  // dt: the run's step (mechanical with mechanics); step_limit: its
  // stability limit (explicit thermal, or the loop's stable step).
  double dt = 0.0, step_limit = 0.0, seconds = 0.0;
  // Wall time spent in each model's steps and solves, s.
  double mechanical_seconds = 0.0, electric_seconds = 0.0, thermal_seconds = 0.0;
  RunRecord record;  // with mechanics
};

// Throws InputError for a scene with nothing to step, a bad duration or
// step, or an explicit step above the limit without force_step.
RunReport run(Scene& s, const RunSettings& settings);

}  // namespace ohm
