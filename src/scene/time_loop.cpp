#include "scene/time_loop.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/error.h"
#include "io/checkpoint.h"
#include "io/state_file.h"
#include "scene/interruption.h"
#include "scene/scene_heat.h"

namespace ohm {

namespace {
using Clock = std::chrono::steady_clock;

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g s", s);
  return b;
}

// "[#####.....] 52 %, t = 2.6e-04 s, 12 s left" on one stderr line.
void show_progress(double fraction, double time, double elapsed) {
  const int width = 30, done = static_cast<int>(fraction * width);
  const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\rsim:run [%.*s%.*s] %3.0f %%, t = %.3e s, %.0f s left ", done,
               "##############################", width - done, "..............................", 100 * fraction, time,
               left);
}

// The run's span in seconds (duration, or from now to end_time).
double run_duration(const Scene& s, const RunSettings& r) {
  double duration = r.duration;
  if (r.end_time != 0) {
    if (r.duration != 0) throw InputError("sim:run: give duration or end_time, not both");
    if (!std::isfinite(r.end_time) || !(r.end_time > s.time))
      throw InputError("sim:run: end_time = " + seconds_text(r.end_time) + " must come after the scene's time t = " +
                       seconds_text(s.time));
    duration = r.end_time - s.time;
  }
  if (!(duration > 0) || !std::isfinite(duration))
    throw InputError("sim:run: duration must be positive, got " + number_text(duration));
  return duration;
}

// The thermal step of a scene without mechanics, and why; `limit` is the
// explicit limit.
double thermal_step(const ThermalSettings& ts, const RunSettings& r, double limit, std::string& why) {
  const double dt = r.dt;
  if (ts.stepping == Stepping::explicit_euler) {
    if (dt == 0) {
      if (!std::isfinite(limit))
        throw InputError("sim:run: no element conducts heat, so there is no explicit step limit; give dt =");
      why = "at most the explicit limit min C_i / sum g_ij = " + seconds_text(limit);
      return limit;
    }
    if (dt > limit && !r.force_step)
      throw InputError("sim:run: dt = " + seconds_text(dt) + " exceeds the explicit step limit " + seconds_text(limit) +
                       " (min over elements of C_i / sum_j g_ij; above it temperatures overshoot and then diverge); "
                       "use a smaller dt, stepping = \"implicit\", or force_step = true");
    why = dt > limit ? "the scene's dt, forced above the explicit limit " + seconds_text(limit)
                     : "the scene's dt (explicit limit " + seconds_text(limit) + ")";
    return dt;
  }
  if (dt == 0) throw InputError("sim:run: implicit stepping needs dt = (any size is stable)");
  why = "the scene's dt (implicit: any step is stable; explicit limit " + seconds_text(limit) + ")";
  return dt;
}

// The mechanical step, and why.
double mechanical_step(const BondedMechanics& loop, const RunSettings& r, std::string& why) {
  const double limit = loop.stable_time_step();
  if (r.dt == 0) {
    if (!std::isfinite(limit)) throw InputError("sim:run: the domain has no bonds, so no stable step; give dt =");
    why = "the beam network's stable step 2 / omega_max = " + seconds_text(limit);
    return limit;
  }
  if (r.dt > limit && !r.force_step)
    throw InputError("sim:run: dt = " + seconds_text(r.dt) + " exceeds the beam network's stable step " +
                     seconds_text(limit) + " (2 / omega_max, from a bound that holds for any packing); use a "
                     "smaller dt or force_step = true");
  why = "the scene's dt (stable step " + seconds_text(limit) + ")";
  return r.dt;
}

// Thermal sub-cycling with mechanics: conduction steps every k mechanical
// steps of dt, k dt within the explicit limit, and k at most `most` (the
// rest lengths then follow the temperatures closely; see time_loop.h).
std::size_t steps_within_limit(double limit, double dt, std::size_t most) {
  const double k = std::floor(limit / dt);
  return !(k >= 1) ? 1 : k >= static_cast<double>(most) ? most : static_cast<std::size_t>(k);
}

bool resistivity_follows_temperature(const Scene& s) {
  for (const Material& m : s.materials())
    if (m.temperature_dependent()) return true;
  return false;
}

// What the run will do, said at its start.
std::string plan_text(const Scene& s, double duration, std::size_t steps, double dt, const std::string& why,
                      std::size_t conduction_every) {
  const bool dependent = resistivity_follows_temperature(s);
  std::string electric;
  if (s.electric) {
    std::vector<std::string> changes;
    if (dependent)
      changes.push_back("an element's resistivity has moved by more than " +
                        std::to_string(s.electric->resolve_tolerance));
    if (s.mechanics)
      changes.push_back("bonds break or a bond's length has moved by more than " +
                        std::to_string(s.mechanics->settings.length_tolerance));
    if (changes.empty()) {
      electric = "electric (network fixed during the run: solved once), ";
    } else {
      electric = std::string("electric (") + (dependent ? "resistivity follows temperature: " : "") +
                 "solved again, warm-started, whenever ";
      for (std::size_t k = 0; k < changes.size(); ++k) electric += (k ? " or " : "") + changes[k];
      electric += " since the last solve), ";
    }
  }
  const std::string joule = s.electric ? " with Joule heating" : "";
  if (!s.mechanics)
    return "sim:run: " + seconds_text(duration) + " in " + std::to_string(steps) + " " +
           stepping_name(s.thermal->settings.stepping) + " thermal steps of " + seconds_text(dt) + " (" + why +
           "); models: " + electric + "thermal" + joule + "; mechanics not modelled";
  std::string thermal = "thermal not modelled";
  if (s.thermal)
    thermal = "thermal" + joule + " (" + stepping_name(s.thermal->settings.stepping) + " steps of " +
              seconds_text(static_cast<double>(conduction_every) * dt) + ", one every " +
              std::to_string(conduction_every) + " mechanical steps, within its explicit limit; thermal expansion "
              "sets the beams' rest lengths)";
  return "sim:run: " + seconds_text(duration) + " in " + std::to_string(steps) + " mechanical steps of " +
         seconds_text(dt) + " (" + why + "); models: mechanics (" + std::to_string(s.mechanics->loop->count()) +
         " elements, " + std::to_string(s.mechanics->loop->bonds().bond_count()) + " beam bonds, " +
         std::to_string(s.mechanics->loop->broken_count()) + " broken), " + electric + thermal;
}

// With mechanics: conduction steps every this many mechanical steps of dt.
std::size_t conduction_interval(const ThermalSettings& ts, const RunSettings& r, double dt, double limit) {
  if (r.thermal_every == 0) return steps_within_limit(limit, dt, 10);
  if (ts.stepping == Stepping::explicit_euler && static_cast<double>(r.thermal_every) * dt > limit && !r.force_step)
    throw InputError("sim:run: thermal_every = " + std::to_string(r.thermal_every) + " mechanical steps of " +
                     seconds_text(dt) + " is a thermal step above the explicit limit " + seconds_text(limit) +
                     "; use fewer, stepping = \"implicit\", or force_step = true");
  return r.thermal_every;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

RunReport run(Scene& s, const RunSettings& r) {
  const double duration = run_duration(s, r);
  if (!s.thermal && !s.mechanics)
    throw InputError("sim:run: the scene has no model that evolves in time (add thermal = {...} or mechanics = "
                     "{...}); for the electrical problem alone use sim:solve()");
  if (!(r.dt >= 0) || !std::isfinite(r.dt)) throw InputError("sim:run: dt must be positive, got " + number_text(r.dt));
  if (!s.mechanics && (r.record_every > 0 || r.thermal_every > 0))
    throw InputError(std::string("sim:run: ") + (r.record_every > 0 ? "record_every" : "thermal_every") +
                     " = needs a scene with mechanics (it counts mechanical steps)");
  RunReport out;
  const auto start = Clock::now();
  std::optional<SceneHeat> heat;
  if (s.thermal) heat.emplace(s);
  const double thermal_limit = heat ? heat->explicit_step_limit() : HUGE_VAL;

  // The step, and why; with mechanics, how often heat conduction steps.
  std::string why;
  std::size_t conduction_every = 1;
  double dt = 0.0;
  if (s.mechanics) {
    dt = mechanical_step(*s.mechanics->loop, r, why);
    out.step_limit = s.mechanics->loop->stable_time_step();
    if (heat) conduction_every = conduction_interval(s.thermal->settings, r, dt, thermal_limit);
  } else {
    dt = thermal_step(s.thermal->settings, r, thermal_limit, why);
    out.step_limit = thermal_limit;
  }
  // Whole steps of dt when the span holds a whole number of them (see
  // RunSettings::dt), else equal steps ending at t + duration.
  const double ratio = duration / dt, whole = std::round(ratio);
  if (!(ratio < 1e15))
    throw InputError("sim:run: " + seconds_text(duration) + " in steps of " + seconds_text(dt) + " is " +
                     std::to_string(ratio) + " steps, more than a run can take (10^15)");
  const bool whole_steps = whole >= 1 && std::abs(ratio - whole) <= 1e-6;
  const std::size_t steps = static_cast<std::size_t>(whole_steps ? whole : std::ceil(ratio));
  out.dt = whole_steps ? dt : duration / static_cast<double>(steps);

  out.plan = plan_text(s, duration, steps, out.dt, why, conduction_every);
  if (r.progress) std::fprintf(stderr, "%s\n", out.plan.c_str());

  auto solve_electric = [&] {
    const auto t0 = Clock::now();
    s.solve_electric();
    out.electric_seconds += seconds_since(t0);
    ++out.electric_solves;
    if (heat) heat->forget_sources();
  };
  const std::size_t record_every = r.record_every > 0 ? r.record_every : std::max<std::size_t>(1, steps / 10000);
  std::optional<TimeSeriesWriter> series;
  if (!r.output.empty()) {
    if (s.electric && s.electric_stale()) solve_electric();  // so that the first output has its potentials
    series.emplace(s, r.output);
    series->write_step(s);
  }
  if (s.mechanics) {
    if (s.electric && s.electric_stale()) solve_electric();
    out.record.sample(s);
  }
  bool shown = false;
  auto last_shown = start;
  // Mechanical steps since the last conduction step, and their time: kept
  // by the scene between runs, so that conduction steps fall every k
  // mechanical steps counted from the scene's start and a run cut into
  // pieces takes the same steps.
  MechanicsModel::Pending local;
  MechanicsModel::Pending& pending = s.mechanics ? s.mechanics->conduction_pending : local;
  // On a rank's share a step updates only its own elements and its ghosts;
  // the scene's whole field is made current when something needs it
  // (outputs, checkpoints, the end of the run), or after every step when
  // resistivities or the beams' rest lengths follow the temperatures.
  const bool publish_each_step = (resistivity_follows_temperature(s) && s.electric) || s.mechanics;
  const InterruptGuard guard;
  for (std::size_t k = 0; k < steps; ++k) {
    // 1. Mechanics; a network that changed is rebuilt for heat conduction too.
    if (s.mechanics) {
      const auto t0 = Clock::now();
      s.mechanics->loop->step(out.dt, r.force_step);
      ++out.mechanical_steps;
      out.mechanical_seconds += seconds_since(t0);
      if (s.mechanics->network_changed()) {
        if (s.electric) solve_electric();
        else s.mechanics->note_network_built(*s.domain);
        if (heat) {
          heat.emplace(s);
          if (r.thermal_every == 0)
            conduction_every = std::min(conduction_every, steps_within_limit(heat->explicit_step_limit(), out.dt, 10));
        }
      }
    }
    // 2-3. The electrical problem, only if its network changed, and its heat
    // (the bonds and lengths were checked in 1).
    if (s.electric && s.electric_stale(s.mechanics.has_value())) solve_electric();
    // 4. Heat conduction, then thermal expansion.
    ++pending.steps;
    pending.time += out.dt;
    if (heat && pending.steps >= conduction_every) {
      const auto t0 = Clock::now();
      if (!heat->has_sources()) heat->update_sources();
      const double step = pending.time;
      heat->step(step, publish_each_step);
      s.thermal->heat_in += heat->source_power() * step;
      ++out.thermal_steps;
      if (s.mechanics) s.mechanics->expand(*s.domain, s.temperature(), s.thermal->settings.initial);
      out.thermal_seconds += seconds_since(t0);
      pending = {};
    }
    s.time += out.dt;
    if (s.mechanics && ((k + 1) % record_every == 0 || k + 1 == steps)) out.record.sample(s);
    const bool written = k + 1 == steps || (r.every > 0 && (k + 1) % r.every == 0);
    const bool checkpointed = !r.checkpoint.empty() &&
                              (k + 1 == steps || (r.checkpoint_every > 0 && (k + 1) % r.checkpoint_every == 0));
    const int signal = guard.received();
    if (heat && (written || checkpointed || signal != 0 || k + 1 == steps)) heat->publish();
    if (series && written) series->write_step(s);
    if (checkpointed) {
      save_checkpoint(s, r.checkpoint);
      ++out.checkpoints;
    }
    // 5. SIGINT / SIGTERM: this step is complete; write it, close the
    // output so that it loads, write the checkpoint, and stop.
    if (signal != 0 && k + 1 < steps) {
      std::string where;
      if (series) {
        if (!written) series->write_step(s);
        series->finish(out.record);
        where = "; " + r.output + " holds " + std::to_string(series->steps()) + " steps up to this one and loads";
      }
      if (!r.checkpoint.empty()) {
        if (!checkpointed) save_checkpoint(s, r.checkpoint);
        where += "; checkpoint " + r.checkpoint + " holds this step (continue with ohm.restart)";
      }
      if (shown) std::fprintf(stderr, "\n");
      throw Interrupted("sim:run: interrupted by " + std::string(signal_name(signal)) + " after step " +
                        std::to_string(k + 1) + " of " + std::to_string(steps) + " (t = " + seconds_text(s.time) + ")" +
                        where);
    }
    const auto now = Clock::now();
    if (r.progress && now - start > std::chrono::seconds(2) && now - last_shown > std::chrono::milliseconds(500)) {
      show_progress(static_cast<double>(k + 1) / static_cast<double>(steps), s.time,
                    std::chrono::duration<double>(now - start).count());
      shown = true;
      last_shown = now;
    }
  }
  if (series) {
    series->finish(out.record);
    out.outputs = series->steps();
  }
  out.seconds = seconds_since(start);
  if (shown) {
    show_progress(1.0, s.time, out.seconds);
    std::fprintf(stderr, "\n");
  }
  return out;
}

}  // namespace ohm
