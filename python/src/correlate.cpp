// Time series: lag correlation, moving windows, slip events, epoch averages, prediction.
#include <cmath>

#include "common.hpp"
#include "interruptible.hpp"
#include "forcescape/correlate/epoch_average.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/moving_correlation.hpp"
#include "forcescape/correlate/predictive_power.hpp"
#include "forcescape/correlate/slip_events.hpp"
#include "forcescape/correlate/surrogates.hpp"

namespace forcescape::python {
namespace {
namespace cr = correlate;

std::vector<double> vec(py::object o) {
  if (o.is_none()) return {};
  DoubleArray a(o.cast<py::array>());
  auto s = as_span(a);
  return {s.begin(), s.end()};
}

std::vector<cr::EventSpan> spans(py::object starts, py::object ends) {
  using I64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  I64 s(starts.cast<py::array>()), e(ends.cast<py::array>());
  if (s.ndim() != 1 || e.ndim() != 1 || s.size() != e.size())
    throw py::value_error("event starts and ends must be 1-D arrays of the same length");
  std::vector<cr::EventSpan> out(static_cast<std::size_t>(s.size()));
  for (py::ssize_t i = 0; i < s.size(); ++i) {
    if (s.data()[i] < 0 || e.data()[i] < s.data()[i])
      throw py::value_error("event " + std::to_string(i) + ": needs 0 <= start <= end");
    out[i] = {static_cast<std::size_t>(s.data()[i]), static_cast<std::size_t>(e.data()[i])};
  }
  return out;
}

py::dict xcorr(py::object x, py::object y, std::ptrdiff_t max_lag, const std::string& method,
               const std::string& nan, double level, std::size_t surrogates, const std::string& kind,
               std::size_t block, std::uint64_t seed) {
  auto xs = vec(x), ys = vec(y);
  cr::LagCorrelationOptions o;
  if (max_lag < 0) throw py::value_error("max_lag must be >= 0");
  o.max_lag = max_lag;
  if (method == "auto") o.method = cr::CorrelationMethod::automatic;
  else if (method == "direct") o.method = cr::CorrelationMethod::direct;
  else if (method == "fft") o.method = cr::CorrelationMethod::fft;
  else throw py::value_error("method must be 'auto', 'direct' or 'fft', got '" + method + "'");
  if (nan == "refuse") o.nan = cr::NanPolicy::refuse;
  else if (nan == "skip") o.nan = cr::NanPolicy::skip;
  else throw py::value_error("nan must be 'refuse' or 'skip', got '" + nan + "'");
  if (!(level > 0 && level < 1)) throw py::value_error("level must be in (0, 1)");
  auto data = std::make_shared<std::pair<std::vector<double>, std::vector<double>>>(std::move(xs), std::move(ys));
  cr::LagCorrelation c = cancellable([data, o] { return cr::lag_correlation(data->first, data->second, o); });
  std::vector<std::int64_t> lags(c.r.size());
  for (std::size_t i = 0; i < lags.size(); ++i) lags[i] = c.lag(i);
  auto peak = cr::correlation_peak(c);
  py::dict out;
  out["n"] = c.n;
  out["max_lag"] = c.max_lag;
  out["peak_lag"] = peak.lag;
  out["peak_r"] = peak.r;
  out["white_noise_band"] = cr::white_noise_band(c.n, level);
  out["white_noise_band_all_lags"] = cr::white_noise_band_all_lags(c.n, c.max_lag, level);
  out["method"] = c.method_used == cr::CorrelationMethod::fft ? "fft" : "direct";
  out["lag"] = to_numpy(std::move(lags));
  out["r"] = to_numpy(std::move(c.r));
  if (surrogates > 0) {
    cr::SurrogateOptions so;
    if (kind == "phase") so.kind = cr::SurrogateKind::phase;
    else if (kind == "block") so.kind = cr::SurrogateKind::block;
    else throw py::value_error("surrogate must be 'phase' or 'block', got '" + kind + "'");
    so.count = surrogates;
    so.block = block;
    so.seed = seed;
    so.level = level;
    const cr::SurrogateTest t =
        cancellable([data, o, so] { return cr::surrogate_test(data->first, data->second, o, so); });
    out["surrogate_p"] = t.p_value;
    out["surrogate_band"] = t.band;
    out["surrogates"] = t.count;
  }
  return out;
}

py::dict movcorr(py::object x, py::object y, std::size_t window, std::size_t step, std::size_t first,
                 std::ptrdiff_t lag) {
  auto xs = vec(x), ys = vec(y);
  auto w = cr::moving_correlation(xs, ys, {window, step, first, lag});
  std::vector<std::int64_t> c(w.size()), b(w.size()), e(w.size());
  std::vector<double> r(w.size());
  py::list status;
  for (std::size_t i = 0; i < w.size(); ++i) {
    c[i] = static_cast<std::int64_t>(w[i].center);
    b[i] = w[i].begin;
    e[i] = w[i].end;
    r[i] = w[i].r;
    status.append(cr::to_string(w[i].status));
  }
  py::dict out;
  out["center"] = to_numpy(std::move(c));
  out["begin"] = to_numpy(std::move(b));
  out["end"] = to_numpy(std::move(e));
  out["r"] = to_numpy(std::move(r));
  out["status"] = status;
  return out;
}

py::dict events(py::object v, py::object coarse, std::size_t min_samples, py::object time, double rate,
                py::object position, double merge_fraction, double min_size_fraction, bool raw) {
  auto vs = vec(v), ts = vec(time), ps = vec(position);
  cr::SlipEventOptions o;
  if (!coarse.is_none()) o.coarse_threshold = coarse.cast<double>();
  o.min_samples = min_samples;
  if (!(merge_fraction >= 0)) throw py::value_error("merge_fraction must be >= 0");
  if (!(min_size_fraction >= 0 && min_size_fraction <= 1)) throw py::value_error("min_size_fraction must be in [0, 1]");
  o.merge_fraction = merge_fraction;
  o.min_size_fraction = min_size_fraction;
  o.raw = raw;
  if (!(rate > 0) || std::isinf(rate)) throw py::value_error("rate must be a positive number (Hz)");
  auto d = cr::detect_slip_events(vs, o, ts, rate, ps);
  using E = cr::SlipEvent;
  const auto& ev = d.events;
  py::dict out;
  out["start"] = column<std::int64_t>(ev, &E::start);
  out["end"] = column<std::int64_t>(ev, &E::end);
  out["peak"] = column<std::int64_t>(ev, &E::peak);
  out["peak_velocity"] = column<double>(ev, &E::peak_velocity);
  out["duration"] = column<double>(ev, &E::duration);
  out["size"] = column<double>(ev, &E::size);
  out["excess"] = column<double>(ev, &E::excess);
  out["truncated"] = flag_column(ev, &E::truncated);
  out["coarse_threshold"] = d.coarse_threshold;
  out["start_threshold"] = d.start_threshold;
  out["stick_mean"] = d.stick_mean;
  out["stick_std"] = d.stick_std;
  out["stick_samples"] = d.stick_samples;
  out["candidates"] = d.candidates;
  out["merged"] = d.merged;
  out["not_unloading"] = d.not_unloading;
  out["too_small"] = d.too_small;
  return out;
}

py::dict epoch(py::object series, py::object starts, py::object ends, std::size_t before, std::size_t after,
               bool into_prev, bool into_next, py::object selected) {
  auto s = vec(series);
  auto ev = spans(starts, ends);
  std::vector<std::size_t> sel;
  if (!selected.is_none())
    for (auto i : selected.cast<std::vector<std::int64_t>>()) {
      if (i < 0 || static_cast<std::size_t>(i) >= ev.size())
        throw py::value_error("selected: event " + std::to_string(i) + " does not exist");
      sel.push_back(static_cast<std::size_t>(i));
    }
  auto a = cr::epoch_average(s, ev, {before, after, into_prev, into_next}, sel);
  std::vector<std::int64_t> off(a.mean.size()), used(a.used.begin(), a.used.end());
  for (std::size_t i = 0; i < off.size(); ++i) off[i] = a.first_offset + static_cast<std::int64_t>(i);
  py::list excl;
  for (const auto& x : a.excluded) excl.append(py::make_tuple(x.event, cr::to_string(x.reason)));
  py::dict out;
  out["offset"] = to_numpy(std::move(off));
  out["mean"] = to_numpy(std::move(a.mean));
  out["std"] = to_numpy(std::move(a.std));
  out["sem"] = to_numpy(std::move(a.sem));
  out["used"] = to_numpy(std::move(used));
  out["excluded"] = excl;
  return out;
}

py::dict roc_dict(const cr::RocAuc& r) {
  py::dict out;
  out["auc"] = r.auc;
  out["std_error"] = r.std_error;
  out["ci_low"] = r.ci_low;
  out["ci_high"] = r.ci_high;
  out["positives"] = r.positives;
  out["negatives"] = r.negatives;
  return out;
}

py::dict predict(py::object measure, py::object starts, py::object ends, std::size_t horizon, double level,
                 std::size_t bootstrap, std::size_t block, std::uint64_t seed) {
  auto m = vec(measure);
  auto ev = spans(starts, ends);
  if (horizon < 1) throw py::value_error("horizon must be >= 1 sample");
  if (!(level > 0 && level < 1)) throw py::value_error("level must be in (0, 1)");
  auto in = std::make_shared<std::pair<std::vector<double>, std::vector<cr::EventSpan>>>(std::move(m), std::move(ev));
  const cr::SlipPrediction p = cancellable([in, horizon, level, bootstrap, block, seed] {
    return cr::slip_predictive_power(in->first, in->second, {horizon, level, bootstrap, block, seed});
  });
  py::dict out = roc_dict(p.roc);
  out["boot_low"] = p.boot_low;
  out["boot_high"] = p.boot_high;
  out["samples"] = p.samples;
  return out;
}

py::dict roc(py::object scores, py::object labels, double level) {
  auto s = vec(scores);
  py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> l(labels.cast<py::array>());
  if (static_cast<std::size_t>(l.size()) != s.size())
    throw py::value_error("scores and labels must have the same length");
  for (py::ssize_t i = 0; i < l.size(); ++i)
    if (l.data()[i] > 1) throw py::value_error("labels must be 0 or 1");
  return roc_dict(cr::roc_auc(s, {l.data(), static_cast<std::size_t>(l.size())}, level));
}

}  // namespace

void bind_correlate(py::module_& m) {
  m.def("xcorr", &xcorr);
  m.def("moving_correlation", &movcorr);
  m.def("slip_events", &events);
  m.def("epoch_average", &epoch);
  m.def("predictive_power", &predict);
  m.def("roc_auc", &roc);
  m.def("derivative", [](py::object s, double dt) {
    if (!(dt > 0)) throw py::value_error("dt must be > 0");
    return to_numpy(cr::derivative(vec(s), dt));
  });
}

}  // namespace forcescape::python
