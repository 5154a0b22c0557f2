#pragma once
// The time loop (DESIGN 1.6): each step calls only the models the scene
// turned on, in this order:
//   1. electrical network: solved again only if it changed (so far nothing
//      changes it during a run: it is solved once, before the first step)
//   2. Joule power from the potentials
//   3. heat conduction: one explicit or implicit step
//   (mechanics: not modelled by any scene yet, so never stepped)
// A thermal scene steps at its thermal step: the explicit limit or the
// scene's dt, never a mechanical one.
#include <string>

#include "scene/scene.h"

namespace ohm {

struct RunSettings {
  double duration = 0.0;     // s; or
  double end_time = 0.0;     // s: run from the scene's time to this one (0: use duration)
  // s; 0: the explicit limit (explicit), required for implicit. When the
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
};

struct RunReport {
  std::string plan;           // what the run said at its start
  std::size_t thermal_steps = 0, mechanical_steps = 0, electric_solves = 0, outputs = 0, checkpoints = 0;
  double dt = 0.0, step_limit = 0.0, seconds = 0.0;
};

// Throws InputError for a scene with nothing to step, a bad duration or
// step, or an explicit step above the limit without force_step.
RunReport run(Scene& s, const RunSettings& settings);

}  // namespace ohm
