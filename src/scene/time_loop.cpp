#include "scene/time_loop.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/error.h"
#include "io/checkpoint.h"
#include "io/state_file.h"
#include "scene/interruption.h"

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
}  // namespace

RunReport run(Scene& s, const RunSettings& r) {
  double duration = r.duration;
  if (r.end_time != 0) {
    if (r.duration != 0) throw InputError("sim:run: give duration or end_time, not both");
    if (!std::isfinite(r.end_time) || !(r.end_time > s.time))
      throw InputError("sim:run: end_time = " + seconds_text(r.end_time) + " must come after the scene's time t = " +
                       seconds_text(s.time));
    duration = r.end_time - s.time;
  }
  if (!(duration > 0) || !std::isfinite(duration))
    throw InputError("sim:run: duration must be positive, got " + std::to_string(duration));
  if (!s.thermal)
    throw InputError("sim:run: the scene has no model that evolves in time (add thermal = {...}); "
                     "for the electrical problem alone use sim:solve()");
  RunReport out;
  const auto start = Clock::now();
  const ThermalSettings& ts = s.thermal->settings;
  const HeatConduction heat = s.heat_conduction();
  out.step_limit = heat.explicit_step_limit();

  // The step, and why.
  std::string why;
  double dt = r.dt;
  if (!(dt >= 0) || !std::isfinite(dt)) throw InputError("sim:run: dt must be positive, got " + std::to_string(dt));
  if (ts.stepping == Stepping::explicit_euler) {
    if (dt == 0) {
      if (!std::isfinite(out.step_limit))
        throw InputError("sim:run: no element conducts heat, so there is no explicit step limit; give dt =");
      dt = out.step_limit;
      why = "at most the explicit limit min C_i / sum g_ij = " + seconds_text(out.step_limit);
    } else if (dt > out.step_limit && !r.force_step) {
      throw InputError("sim:run: dt = " + seconds_text(dt) + " exceeds the explicit step limit " +
                       seconds_text(out.step_limit) +
                       " (min over elements of C_i / sum_j g_ij; above it temperatures overshoot and then diverge); "
                       "use a smaller dt, stepping = \"implicit\", or force_step = true");
    } else {
      why = dt > out.step_limit ? "the scene's dt, forced above the explicit limit " + seconds_text(out.step_limit)
                                : "the scene's dt (explicit limit " + seconds_text(out.step_limit) + ")";
    }
  } else {
    if (dt == 0) throw InputError("sim:run: implicit stepping needs dt = (any size is stable)");
    why = "the scene's dt (implicit: any step is stable; explicit limit " + seconds_text(out.step_limit) + ")";
  }
  // Whole steps of dt when the span holds a whole number of them (see
  // RunSettings::dt), else equal steps ending at t + duration.
  const double ratio = duration / dt, whole = std::round(ratio);
  const bool whole_steps = whole >= 1 && std::abs(ratio - whole) <= 1e-6;
  const std::size_t steps = static_cast<std::size_t>(whole_steps ? whole : std::ceil(ratio));
  out.dt = whole_steps ? dt : duration / static_cast<double>(steps);

  bool dependent = false;  // does any resistivity follow the temperature?
  for (const Material& m : s.domain->materials) dependent = dependent || m.temperature_dependent();
  std::string electric;
  if (s.electric)
    electric = dependent ? "electric (resistivity follows temperature: solved again, warm-started, whenever an "
                           "element's resistivity has moved by more than " +
                               std::to_string(s.electric->resolve_tolerance) + " since the last solve), "
                         : "electric (network fixed during the run: solved once), ";
  out.plan = "sim:run: " + seconds_text(duration) + " in " + std::to_string(steps) + " " +
             stepping_name(ts.stepping) + " thermal steps of " + seconds_text(out.dt) + " (" + why + "); models: " +
             electric + "thermal" + (s.electric ? " with Joule heating" : "") + "; mechanics not modelled";
  if (r.progress) std::fprintf(stderr, "%s\n", out.plan.c_str());

  std::vector<double>& T = s.temperature();
  heat.impose(T);
  std::vector<double> Q;
  double source_power = 0.0;  // into free elements
  auto update_sources = [&] {
    Q = heat.sources(s.electric ? s.joule_power() : std::vector<double>{});
    source_power = 0.0;
    for (std::size_t i = 0; i < Q.size(); ++i)
      if (heat.free()[i]) source_power += Q[i];
  };
  std::optional<TimeSeriesWriter> series;
  if (!r.output.empty()) {
    if (s.electric && s.electric_stale()) {  // so that the first output has its potentials
      s.solve_electric();
      ++out.electric_solves;
    }
    series.emplace(s, r.output);
    series->write_step(s);
  }
  bool shown = false;
  auto last_shown = start;
  const InterruptGuard guard;
  for (std::size_t k = 0; k < steps; ++k) {
    // 1-2. The electrical problem, only if its network changed, and its heat.
    if (s.electric && s.electric_stale()) {
      s.solve_electric();
      ++out.electric_solves;
      Q.clear();
    }
    if (Q.empty()) update_sources();
    // 3. Heat conduction.
    if (ts.stepping == Stepping::explicit_euler) heat.step_explicit(T, Q, out.dt, ts.solver.ranks());
    else heat.step_implicit(T, Q, out.dt, ts.solver);
    s.thermal->heat_in += source_power * out.dt;
    s.time += out.dt;
    ++out.thermal_steps;
    const bool written = k + 1 == steps || (r.every > 0 && (k + 1) % r.every == 0);
    if (series && written) series->write_step(s);
    const bool checkpointed = !r.checkpoint.empty() &&
                              (k + 1 == steps || (r.checkpoint_every > 0 && (k + 1) % r.checkpoint_every == 0));
    if (checkpointed) {
      save_checkpoint(s, r.checkpoint);
      ++out.checkpoints;
    }
    // 4. SIGINT / SIGTERM: this step is complete; write it, close the
    // output so that it loads, write the checkpoint, and stop.
    if (const int signal = guard.received(); signal != 0 && k + 1 < steps) {
      std::string where;
      if (series) {
        if (!written) series->write_step(s);
        series->finish();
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
    series->finish();
    out.outputs = series->steps();
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (shown) {
    show_progress(1.0, s.time, out.seconds);
    std::fprintf(stderr, "\n");
  }
  return out;
}

}  // namespace ohm
