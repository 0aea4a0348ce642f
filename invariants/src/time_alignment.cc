// Time offset and clock drift from invariant signals (docs/math.md 7 (ii)); see time_alignment.h.
#include "axxb/invariants/time_alignment.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <exception>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <sstream>
#include <thread>

#include "axxb/invariants/zncc.h"

namespace axxb::invariants {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require_positive(double x, const char* what) {
  if (!(x > 0) || !std::isfinite(x)) {
    std::ostringstream msg;
    msg << "time alignment: " << what << " must be positive and finite, got " << x;
    throw InvalidArgument(msg.str());
  }
}

void validate_options(const TimeAlignmentOptions& o) {
  require_positive(o.window, "window");
  require_positive(o.step, "step");
  if (o.step > o.window) {
    std::ostringstream msg;
    msg << "time alignment: step " << o.step << " s exceeds the window " << o.window << " s";
    throw InvalidArgument(msg.str());
  }
  if (!(o.max_offset > 0)) throw InvalidArgument("time alignment: max_offset must be > 0");
  if (!std::isfinite(o.offset_center)) {
    throw InvalidArgument("time alignment: offset_center must be finite");
  }
  if (!(o.max_gap >= 0) || !std::isfinite(o.max_gap)) {
    throw InvalidArgument("time alignment: max_gap must be finite and >= 0");
  }
  require_positive(o.max_gap_factor, "max_gap_factor");
  if (!(o.min_overlap_fraction > 0 && o.min_overlap_fraction <= 1)) {
    throw InvalidArgument("time alignment: min_overlap_fraction must be in (0, 1]");
  }
  if (o.min_overlap_samples < 3) {
    throw InvalidArgument("time alignment: min_overlap_samples must be >= 3");
  }
  if (!(o.max_peak_ratio > 0 && o.max_peak_ratio <= 1)) {
    throw InvalidArgument("time alignment: max_peak_ratio must be in (0, 1]");
  }
  if (!(o.min_peak > -1 && o.min_peak <= 1)) {
    throw InvalidArgument("time alignment: min_peak must be in (-1, 1]");
  }
  if (!(o.min_signal_std >= 0) || !std::isfinite(o.min_signal_std)) {
    throw InvalidArgument("time alignment: min_signal_std must be finite and >= 0");
  }
  if (!(o.distinct_misfit_factor >= 1)) {  // infinity allowed: the ratio test alone
    throw InvalidArgument("time alignment: distinct_misfit_factor must be >= 1");
  }
  if (!(o.lobe_drop > 0 && o.lobe_drop < 2)) {
    throw InvalidArgument("time alignment: lobe_drop must be in (0, 2)");
  }
  if (o.estimate_drift) {
    require_positive(o.max_drift, "max_drift");
    require_positive(o.drift_search_duration, "drift_search_duration");
    if (o.max_drift >= 0.1) throw InvalidArgument("time alignment: max_drift must be < 0.1");
  }
  if (o.segments < 1) throw InvalidArgument("time alignment: segments must be >= 1");
  require_positive(o.min_segment_duration, "min_segment_duration");
  if (!(o.fft_threshold >= 0)) throw InvalidArgument("time alignment: fft_threshold must be >= 0");
  if (o.threads < 1) throw InvalidArgument("time alignment: threads must be >= 1");
}

// a() and b(), on two threads when threads >= 2 (they must not share mutable state); an
// exception of either is rethrown here.
template <typename A, typename B>
void side_by_side(int threads, A&& a, B&& b) {
  if (threads < 2) {
    a();
    b();
    return;
  }
  std::exception_ptr thrown;
  std::thread t([&] {
    try {
      a();
    } catch (...) {
      thrown = std::current_exception();
    }
  });
  b();  // if b throws, t still has to be joined
  t.join();
  if (thrown) std::rethrow_exception(thrown);
}

// Evaluates the windowed invariant g(s) of one stream at arbitrary times, with the gap mask.
class InvariantSampler {
 public:
  InvariantSampler(const PoseStream& stream, InvariantSignal signal, double window, double max_gap,
                   double max_gap_factor)
      : stream_(stream), signal_(signal), window_(window), begin_(stream), end_(stream) {
    const double gap = gap_threshold(stream, max_gap, max_gap_factor);
    const std::size_t n = stream.size();
    // gaps_before_[k] = number of gap segments among 0..k-1, so the segments k0..k1 contain a
    // gap iff gaps_before_[k1 + 1] > gaps_before_[k0].
    gaps_before_.assign(n, 0);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      gaps_before_[k + 1] = gaps_before_[k] + (stream.t[k + 1] - stream.t[k] > gap ? 1 : 0);
    }
  }

  // g(s) into *g, or false when [s, s+D] leaves the stream or touches a gap; with other, the
  // other invariant of the same window too (kAuto samples both from one interpolation).
  bool at(double s, double* g, double* other = nullptr) {
    const double e = s + window_;
    if (!(s >= stream_.front()) || !(e <= stream_.back())) return false;
    const lie::Se3d H0 = begin_.at(s);
    const std::size_t k0 = begin_.segment();
    const lie::Se3d H1 = end_.at(e);
    std::size_t k1 = end_.segment();
    // A window ending exactly on a stamp does not use the segment that starts there.
    if (k1 > k0 && stream_.t[k1] == e) --k1;
    if (gaps_before_[k1 + 1] != gaps_before_[k0]) return false;
    const lie::Se3d rel = H0.inverse() * H1;
    *g = signal_ == InvariantSignal::kTranslation ? rel.translation().norm() : rel.so3().angle();
    if (other)
      *other =
          signal_ == InvariantSignal::kTranslation ? rel.so3().angle() : rel.translation().norm();
    return true;
  }

 private:
  const PoseStream& stream_;
  InvariantSignal signal_;
  double window_;
  StreamCursor begin_, end_;
  std::vector<std::size_t> gaps_before_;
};

struct SignalStats {
  std::size_t count = 0;
  double mean = 0, std = 0;
};

SignalStats signal_stats(const SampledSignal& s) {
  SignalStats st;
  double sum = 0;
  for (std::size_t i = 0; i < s.value.size(); ++i) {
    if (s.valid[i]) {
      sum += s.value[i];
      ++st.count;
    }
  }
  if (st.count == 0) return st;
  st.mean = sum / st.count;
  double ss = 0;
  for (std::size_t i = 0; i < s.value.size(); ++i) {
    if (s.valid[i]) ss += (s.value[i] - st.mean) * (s.value[i] - st.mean);
  }
  st.std = std::sqrt(ss / st.count);
  return st;
}

// ZNCC at one lag by direct sums over the valid overlap (zncc.h): eye sample j against hand
// sample j + lag.
double zncc_direct(const SampledSignal& a, const SampledSignal& b, long lag,
                   std::size_t min_overlap, std::size_t* overlap = nullptr) {
  return zncc_at_lag(a.value, a.valid, b.value, b.valid, lag, min_overlap, overlap);
}

// FFTW's planner is not thread-safe (FFTW manual, "Thread safety"): plans are made and destroyed
// under one mutex; fftw_execute on distinct plans/arrays is safe.
std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
using RealBuffer = std::unique_ptr<double[], FftwFree>;
using ComplexBuffer = std::unique_ptr<fftw_complex[], FftwFree>;

// Smallest n >= m of the form 2^a 3^b 5^c 7^d (FFTW is fastest on such sizes).
std::size_t good_fft_size(std::size_t m) {
  for (std::size_t n = std::max<std::size_t>(m, 1);; ++n) {
    std::size_t r = n;
    for (std::size_t p : {2, 3, 5, 7}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return n;
  }
}

// All six cross-correlations r_XY[L] = sum_j Y[j] X[j + L] needed by the per-lag ZNCC, by FFT.
class FftCorrelator {
 public:
  explicit FftCorrelator(std::size_t n) : n_(n), nc_(n / 2 + 1) {
    real_ = RealBuffer(static_cast<double*>(fftw_malloc(sizeof(double) * n_)));
    spec_ = ComplexBuffer(static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * nc_)));
    if (!real_ || !spec_) throw std::bad_alloc();
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    forward_ = fftw_plan_dft_r2c_1d(static_cast<int>(n_), real_.get(), spec_.get(), FFTW_ESTIMATE);
    inverse_ = fftw_plan_dft_c2r_1d(static_cast<int>(n_), spec_.get(), real_.get(), FFTW_ESTIMATE);
  }
  ~FftCorrelator() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fftw_destroy_plan(forward_);
    fftw_destroy_plan(inverse_);
  }
  FftCorrelator(const FftCorrelator&) = delete;
  FftCorrelator& operator=(const FftCorrelator&) = delete;

  // Spectrum of x zero-padded to n, x[i] = f(i) for i < m.
  template <typename F>
  std::vector<std::complex<double>> spectrum(std::size_t m, F&& f) {
    std::fill(real_.get(), real_.get() + n_, 0.0);
    for (std::size_t i = 0; i < m; ++i) real_[i] = f(i);
    fftw_execute(forward_);
    std::vector<std::complex<double>> out(nc_);
    for (std::size_t k = 0; k < nc_; ++k) out[k] = {spec_[k][0], spec_[k][1]};
    return out;
  }

  // r[L mod n] = sum_j y[j] x[j + L] from the spectra X, Y: IFFT(conj(Y) X) / n.
  std::vector<double> correlate(const std::vector<std::complex<double>>& X,
                                const std::vector<std::complex<double>>& Y) {
    for (std::size_t k = 0; k < nc_; ++k) {
      const std::complex<double> p = std::conj(Y[k]) * X[k];
      spec_[k][0] = p.real();
      spec_[k][1] = p.imag();
    }
    fftw_execute(inverse_);
    std::vector<double> r(real_.get(), real_.get() + n_);
    for (double& v : r) v /= static_cast<double>(n_);
    return r;
  }

 private:
  std::size_t n_, nc_;
  RealBuffer real_;
  ComplexBuffer spec_;
  fftw_plan forward_ = nullptr, inverse_ = nullptr;
};

std::vector<double> zncc_fft(const SampledSignal& a, const SampledSignal& b, long lag_min,
                             long lag_max, std::size_t min_overlap) {
  const std::size_t na = a.value.size(), nb = b.value.size();
  // Centre on the global means first: the per-lag variances are then differences of numbers of
  // the same size as the result, not of numbers mean^2 larger.
  const SignalStats sa = signal_stats(a), sb = signal_stats(b);
  // Each signal's mask (0), centred value (1) and its square (2), written straight into the FFT
  // buffer; the spectra are made in an order that frees each as soon as its last correlation is
  // done (at most four at a time, instead of six spectra and six input copies: the largest
  // allocation of calibrate on long logs).
  const auto x_of = [](const SampledSignal& s, double mean, int power) {
    return [&s, mean, power](std::size_t i) {
      if (!s.valid[i]) return 0.0;
      const double x = s.value[i] - mean;
      return power == 0 ? 1.0 : (power == 1 ? x : x * x);
    };
  };
  const std::size_t n = good_fft_size(na + nb - 1);
  FftCorrelator fft(n);
  std::vector<std::complex<double>> B0 = fft.spectrum(nb, x_of(b, sb.mean, 0));
  std::vector<std::complex<double>> A0 = fft.spectrum(na, x_of(a, sa.mean, 0));
  const std::vector<double> cnt = fft.correlate(A0, B0);
  std::vector<std::complex<double>> A1 = fft.spectrum(na, x_of(a, sa.mean, 1));
  const std::vector<double> s_a = fft.correlate(A1, B0);
  std::vector<std::complex<double>> A2 = fft.spectrum(na, x_of(a, sa.mean, 2));
  const std::vector<double> s_aa = fft.correlate(A2, B0);
  A2 = {};
  B0 = {};
  std::vector<std::complex<double>> B1 = fft.spectrum(nb, x_of(b, sb.mean, 1));
  const std::vector<double> s_b = fft.correlate(A0, B1);
  const std::vector<double> s_ab = fft.correlate(A1, B1);
  A1 = {};
  B1 = {};
  const std::vector<double> s_bb = fft.correlate(A0, fft.spectrum(nb, x_of(b, sb.mean, 2)));
  A0 = {};
  // Variances below this are rounding noise of the FFT (absolute error ~ eps n max|x|^2).
  const double floor_a = 1e-10 * sa.std * sa.std, floor_b = 1e-10 * sb.std * sb.std;
  std::vector<double> c(static_cast<std::size_t>(lag_max - lag_min + 1));
  for (long L = lag_min; L <= lag_max; ++L) {
    const std::size_t idx = static_cast<std::size_t>(L >= 0 ? L : static_cast<long>(n) + L);
    // The pair count is an integer carried through the FFT with rounding error.
    ZnccMoments m;
    m.count = std::round(cnt[idx]);
    m.sx = s_a[idx];
    m.sy = s_b[idx];
    m.sxx = s_aa[idx];
    m.syy = s_bb[idx];
    m.sxy = s_ab[idx];
    c[static_cast<std::size_t>(L - lag_min)] = zncc_from_moments(m, min_overlap, floor_a, floor_b);
  }
  return c;
}

// The main lobe around the peak ends, on each side, at the first local minimum at least
// lobe_drop below the peak; returns the best value outside the lobe (-1 if none).
double second_peak(const std::vector<double>& c, std::size_t p, double lobe_drop) {
  const double top = c[p];
  std::size_t hi = p;
  while (hi + 1 < c.size() && std::isfinite(c[hi + 1]) &&
         !(c[hi + 1] > c[hi] && c[hi] <= top - lobe_drop)) {
    ++hi;
  }
  std::size_t lo = p;
  while (lo > 0 && std::isfinite(c[lo - 1]) && !(c[lo - 1] > c[lo] && c[lo] <= top - lobe_drop)) {
    --lo;
  }
  double best = -1;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if ((i < lo || i > hi) && std::isfinite(c[i])) best = std::max(best, c[i]);
  }
  return best;
}

// Parabola through (-1, ym), (0, y0), (1, yp): the vertex offset (docs/math.md 7 (ii) step 5).
double parabola_vertex(double ym, double y0, double yp) {
  const double den = ym - 2 * y0 + yp;
  if (!(den < 0)) return 0;  // not a maximum: keep the integer lag
  return std::clamp((ym - yp) / (2 * den), -0.5, 0.5);
}

struct Peak {
  long lag = 0;
  double value = -kInf;
  double second = -1;
  double delta = 0;      // sub-sample vertex offset (lags)
  double curvature = 0;  // -(y- - 2 y0 + y+), per lag^2
  std::size_t overlap = 0;
  bool at_edge = false;
};

// Best lag in [lag_min, lag_max] from a full ZNCC curve, with the separated second peak and the
// parabola from exact direct sums at L*-1, L*, L*+1.
Peak find_peak(const std::vector<double>& c, long lag_min, const SampledSignal& a,
               const SampledSignal& b, std::size_t min_overlap, double lobe_drop) {
  Peak pk;
  std::size_t p = c.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (std::isfinite(c[i]) && (p == c.size() || c[i] > c[p])) p = i;
  }
  if (p == c.size()) return pk;
  pk.second = second_peak(c, p, lobe_drop);
  // The curve may come from the FFT (or from a linearly resampled signal during the drift
  // search): climb to the local maximum of the exact direct sums, a few lags at most, so that a
  // near-tie at a flat top is not mistaken for a peak at the edge.
  const long lag_max = lag_min + static_cast<long>(c.size()) - 1;
  long L = lag_min + static_cast<long>(p);
  double y0 = zncc_direct(a, b, L, min_overlap, &pk.overlap);
  double ym = zncc_direct(a, b, L - 1, min_overlap);
  double yp = zncc_direct(a, b, L + 1, min_overlap);
  for (int step = 0; step < 4; ++step) {
    if (yp > y0 && L + 1 <= lag_max) {
      ym = y0;
      y0 = yp;
      ++L;
      yp = zncc_direct(a, b, L + 1, min_overlap);
    } else if (ym > y0 && L - 1 >= lag_min) {
      yp = y0;
      y0 = ym;
      --L;
      ym = zncc_direct(a, b, L - 1, min_overlap);
    } else {
      break;
    }
  }
  zncc_direct(a, b, L, min_overlap, &pk.overlap);
  pk.lag = L;
  pk.value = y0;
  if (!std::isfinite(ym) || !std::isfinite(yp) || L <= lag_min || L >= lag_max ||
      !(y0 >= ym && y0 >= yp)) {
    pk.at_edge = true;
    return pk;
  }
  pk.delta = parabola_vertex(ym, y0, yp);
  pk.curvature = -(ym - 2 * y0 + yp);
  return pk;
}

// Lag range for the search: every lag with some overlap, cut to |tau - centre| <= max_offset.
bool lag_range(const SampledSignal& a, const SampledSignal& b, const TimeAlignmentOptions& o,
               long* lag_min, long* lag_max) {
  long lo = -(static_cast<long>(b.value.size()) - 1);
  long hi = static_cast<long>(a.value.size()) - 1;
  if (std::isfinite(o.max_offset)) {
    const double base = a.origin - b.origin;
    lo = std::max(lo,
                  static_cast<long>(std::ceil((o.offset_center - o.max_offset - base) / o.step)));
    hi = std::min(hi,
                  static_cast<long>(std::floor((o.offset_center + o.max_offset - base) / o.step)));
  }
  *lag_min = lo;
  *lag_max = hi;
  return lo <= hi;
}

std::vector<double> zncc_search(const SampledSignal& a, const SampledSignal& b, long lag_min,
                                long lag_max, std::size_t min_overlap, double fft_threshold) {
  const double work =
      static_cast<double>(lag_max - lag_min + 1) * static_cast<double>(b.value.size());
  return zncc_lags(a, b, lag_min, lag_max, min_overlap, work > fft_threshold);
}

// Linear resampling of a grid signal at stretched grid points origin + j h / (1 + d); a sample is
// valid when both neighbours are.
SampledSignal stretch_signal(const SampledSignal& s, double d) {
  SampledSignal out;
  out.origin = s.origin;
  out.step = s.step;
  const double f = 1.0 / (1.0 + d);
  const std::size_t n = s.value.size();
  for (std::size_t j = 0;; ++j) {
    const double x = static_cast<double>(j) * f;
    const std::size_t i = static_cast<std::size_t>(x);
    if (i + 1 >= n) {
      if (i + 1 == n && x == static_cast<double>(i)) {
        out.value.push_back(s.value[i]);
        out.valid.push_back(s.valid[i]);
      }
      break;
    }
    const double u = x - static_cast<double>(i);
    const bool ok = s.valid[i] && s.valid[i + 1];
    out.value.push_back(ok ? (1 - u) * s.value[i] + u * s.value[i + 1] : 0.0);
    out.valid.push_back(ok ? 1 : 0);
  }
  return out;
}

struct Context {
  const PoseStream& hand;
  const PoseStream& eye;
  const TimeAlignmentOptions& o;
  InvariantSignal signal;
};

// With a drift d, D eye-seconds last D (1 + d) hand-seconds; the eye window is D / (1 + d) so that
// both windows span the same hand time (otherwise the eye window's centre sits D d / 2 late:
// 0.01 ms at 200 ppm and D = 0.1 s, measured).
SampledSignal sample(const Context& ctx, const PoseStream& s, double stretch) {
  return sample_invariant_signal(s, ctx.signal, ctx.o.window / (1.0 + stretch), ctx.o.step,
                                 ctx.o.max_gap, ctx.o.max_gap_factor, stretch);
}

// Local offset estimates over K segments of the eye grid, each from a ZNCC over lags around the
// global peak's lag and the parabola.
// b is sampled on the grid stretched by `stretch`, so eye index j is at eye time
// b0 + j h / (1 + stretch).
void segment_offsets(const SampledSignal& a, const SampledSignal& b, long lag_hint,
                     const TimeAlignmentOptions& o, double stretch, double residual_drift,
                     std::vector<double>* times, std::vector<double>* offsets) {
  times->clear();
  offsets->clear();
  const long na = static_cast<long>(a.value.size()), nb = static_cast<long>(b.value.size());
  const long j0 = std::max(0L, -lag_hint), j1 = std::min(nb, na - lag_hint);
  if (j1 <= j0) return;
  const double duration = (j1 - j0) * o.step;
  const int k =
      std::max(1, std::min(o.segments, static_cast<int>(duration / o.min_segment_duration)));
  const long len = (j1 - j0) / k;
  // Lags searched either side of the prediction: 3, plus what a residual drift can move the
  // offset over the overlap.
  const long kHalfWidth = 3 + static_cast<long>(std::ceil(residual_drift * duration / o.step));
  for (int s = 0; s < k; ++s) {
    // The segment alone, its index 0 at b's s0 (lag L on b is lag L + s0 on it): the ZNCC sums
    // skip invalid samples, so they are those of b with everything outside the segment invalid.
    const long s0 = j0 + s * len, s1 = (s + 1 == k) ? j1 : s0 + len;
    SampledSignal seg;
    seg.origin = b.origin;
    seg.step = b.step;
    seg.value.assign(b.value.begin() + s0, b.value.begin() + s1);
    seg.valid.assign(b.valid.begin() + s0, b.valid.begin() + s1);
    double centre = 0;
    std::size_t cnt = 0;
    for (long j = s0; j < s1; ++j) {
      if (b.valid[j]) {
        centre += static_cast<double>(j);
        ++cnt;
      }
    }
    if (cnt < o.min_overlap_samples) continue;
    centre /= static_cast<double>(cnt);
    const long pred = lag_hint;
    std::vector<double> c;
    for (long L = pred - kHalfWidth; L <= pred + kHalfWidth; ++L) {
      c.push_back(zncc_direct(a, seg, L + s0, o.min_overlap_samples));
    }
    const auto it = std::max_element(c.begin(), c.end());
    const std::size_t p = static_cast<std::size_t>(it - c.begin());
    if (!std::isfinite(*it) || p == 0 || p + 1 == c.size() || *it < o.min_peak) continue;
    const double delta = parabola_vertex(c[p - 1], c[p], c[p + 1]);
    const long L = pred - kHalfWidth + static_cast<long>(p);
    times->push_back(b.origin + centre * b.step / (1.0 + stretch));
    offsets->push_back(a.origin - b.origin + (static_cast<double>(L) + delta) * o.step);
  }
}

// Continuous refinement: ZNCC(tau) with the hand signal recomputed from the poses at each eye grid
// time + tau, maximized by golden-section search on [tau0 - h, tau0 + h].
double continuous_refine(const Context& ctx, const SampledSignal& b, double tau0) {
  const TimeAlignmentOptions& o = ctx.o;
  // b may be on a stretched grid; either way eye index j maps to hand time b0 + tau + j h.
  auto score = [&](double tau) {
    InvariantSampler hs(ctx.hand, ctx.signal, o.window, o.max_gap, o.max_gap_factor);
    std::vector<double> x, y;
    for (std::size_t j = 0; j < b.value.size(); ++j) {
      if (!b.valid[j]) continue;
      // Hand time of eye grid point j: b0 + tau + j h on the stretched grid (header).
      const double s = b.origin + tau + static_cast<double>(j) * o.step;
      double g;
      if (hs.at(s, &g)) {
        x.push_back(g);
        y.push_back(b.value[j]);
      }
    }
    return zncc(x, y, o.min_overlap_samples);
  };
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double lo = tau0 - o.step, hi = tau0 + o.step;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = score(x1), f2 = score(x2);
  // 40 iterations shrink the bracket by 0.618^40 ~ 4e-9, i.e. 2e-11 s for h = 5 ms.
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = score(x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = score(x1);
    }
  }
  return 0.5 * (lo + hi);
}

std::string signal_name(InvariantSignal s) {
  return s == InvariantSignal::kTranslation ? "translation" : "rotation";
}

// The hand and eye signals at stretch 0: kAuto samples both invariants from one interpolation of
// each stream (the same numbers as two sample_invariant_signal calls).
struct Signals {
  SampledSignal hand, eye;
};

// Refuses signals with too few valid samples or flat ones; else the overlap a lag needs.
Result<std::size_t> check_signals(const SampledSignal& a, const SampledSignal& b,
                                  const std::string& name, const TimeAlignmentOptions& o) {
  const SignalStats sa = signal_stats(a), sb = signal_stats(b);
  if (sa.count < o.min_overlap_samples || sb.count < o.min_overlap_samples) {
    std::ostringstream msg;
    msg << name << " signal has " << sa.count << " valid hand and " << sb.count
        << " valid eye samples, fewer than " << o.min_overlap_samples << " (window " << o.window
        << " s, step " << o.step << " s)";
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }
  if (sa.std <= o.min_signal_std || sb.std <= o.min_signal_std) {
    std::ostringstream msg;
    msg << name << " signal is flat (std " << sa.std << " hand, " << sb.std << " eye, limit "
        << o.min_signal_std << "): constant-speed or no motion does not fix the offset";
    return Error{ErrorCode::kAmbiguous, msg.str()};
  }
  return std::max<std::size_t>(
      o.min_overlap_samples,
      static_cast<std::size_t>(std::ceil(o.min_overlap_fraction * std::min(sa.count, sb.count))));
}

// The coarse search over a drift grid: the ZNCC curve of the best drift into *c, the drift into
// *drift, the largest residual drift (half the grid step) into *residual_drift.
void drift_grid_search(const SampledSignal& a, const SampledSignal& b0, long lag_min, long lag_max,
                       const TimeAlignmentOptions& o, std::vector<double>* c, double* drift,
                       double* residual_drift) {
  // The grid step h / (2 T) moves the offset by at most h/2 over the T seconds searched. For
  // long logs only the central drift_search_duration seconds of the eye signal take part, so
  // the number of candidates stays bounded; the segment fit then covers the whole overlap.
  SampledSignal bc = b0;
  const double duration = static_cast<double>(b0.value.size()) * o.step;
  double searched = duration;
  if (duration > o.drift_search_duration) {
    const double mid = 0.5 * duration, half = 0.5 * o.drift_search_duration;
    for (std::size_t j = 0; j < bc.valid.size(); ++j) {
      const double x = static_cast<double>(j) * o.step;
      if (x < mid - half || x > mid + half) bc.valid[j] = 0;
    }
    searched = o.drift_search_duration;
  }
  const SignalStats sa = signal_stats(a), sc = signal_stats(bc);
  const std::size_t min_overlap_c = std::max<std::size_t>(
      o.min_overlap_samples,
      static_cast<std::size_t>(std::ceil(o.min_overlap_fraction * std::min(sa.count, sc.count))));
  const double dstep = o.step / (2 * searched);
  *residual_drift = 0.5 * dstep;
  const int nd = static_cast<int>(std::ceil(o.max_drift / dstep));
  double best = -kInf;
  for (int i = -nd; i <= nd; ++i) {
    const double d = i * dstep;
    const SampledSignal bs = stretch_signal(bc, d);
    std::vector<double> cd = zncc_search(a, bs, lag_min, lag_max, min_overlap_c, o.fft_threshold);
    const double top = *std::max_element(cd.begin(), cd.end());
    if (top > best) {
      best = top;
      *drift = d;
      *c = std::move(cd);
    }
  }
}

// Refuses a peak that is missing, weak, rivalled by another offset or at the edge of the search.
std::optional<Error> check_peak(const Peak& pk, const SampledSignal& a, const SampledSignal& b,
                                const std::string& name, std::size_t min_overlap,
                                const TimeAlignmentOptions& o) {
  if (!std::isfinite(pk.value)) {
    std::ostringstream msg;
    msg << "no lag has an overlap of " << min_overlap << " valid samples";
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }
  const double peak_ratio = std::max(pk.second, 0.0) / pk.value;
  auto numbers = [&](std::ostringstream& msg) {
    msg << " (" << name << " signal: peak ZNCC " << pk.value << " at offset "
        << a.origin - b.origin + pk.lag * o.step << " s, second peak " << pk.second << ", ratio "
        << peak_ratio << ")";
  };
  if (pk.value < o.min_peak) {
    std::ostringstream msg;
    msg << "weak correlation: peak below " << o.min_peak;
    numbers(msg);
    return Error{ErrorCode::kAmbiguous, msg.str()};
  }
  // A second peak above max_peak_ratio competes only if it fits about as well as the main one:
  // a smooth, slow, non-periodic signal correlates highly with itself at other lags (second
  // peaks of 0.91-0.96 against a main peak of 0.9997 were measured on 20-120 s simulated logs,
  // bench/streams_accuracy: the rotation signal was refused and the worse translation signal
  // used, with a drift off by 100 ppm), while periodic motion repeats its peak to within noise.
  // The misfits 1 - ZNCC are compared; the main one is floored at 1e-4 so that noise-free
  // periodic motion (both misfits ~1e-13) stays ambiguous.
  const double misfit_peak = std::max(1.0 - pk.value, 1e-4), misfit_second = 1.0 - pk.second;
  if (peak_ratio > o.max_peak_ratio && misfit_second < o.distinct_misfit_factor * misfit_peak) {
    std::ostringstream msg;
    msg << "several offsets fit (periodic motion?): second/peak above " << o.max_peak_ratio
        << "; record non-periodic motion, or bound the search around the expected offset with "
           "max_offset";
    numbers(msg);
    return Error{ErrorCode::kAmbiguous, msg.str()};
  }
  if (pk.at_edge) {
    std::ostringstream msg;
    msg << "the peak lies at the edge of the searched offsets; widen max_offset";
    numbers(msg);
    return Error{ErrorCode::kAmbiguous, msg.str()};
  }
  return std::nullopt;
}

// One pass of the drift fit: the line through the segment offsets of b (stretched by *drift)
// corrects *drift and fills r's drift, offset sigma and segments; *pred becomes the lag that line
// predicts at the reference time.
std::optional<Error> drift_fit_pass(const SampledSignal& a, const SampledSignal& b,
                                    const TimeAlignmentOptions& o, double* drift,
                                    double* residual_drift, long* pred, TimeAlignment* r) {
  std::vector<double> ts, taus;
  segment_offsets(a, b, *pred, o, *drift, *residual_drift, &ts, &taus);
  const std::size_t k = ts.size();
  if (k < 3) {
    std::ostringstream msg;
    msg << "drift needs >= 3 segments of " << o.min_segment_duration << " s with a clear peak, got "
        << k;
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const double s0 = r->reference_time;
  const double mt = std::accumulate(ts.begin(), ts.end(), 0.0) / k;
  const double my = std::accumulate(taus.begin(), taus.end(), 0.0) / k;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < k; ++i) {
    sxx += (ts[i] - mt) * (ts[i] - mt);
    sxy += (ts[i] - mt) * (taus[i] - my);
  }
  const double slope = sxy / sxx;
  double rss = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const double e = taus[i] - (my + slope * (ts[i] - mt));
    rss += e * e;
  }
  const double s2 = rss / static_cast<double>(k - 2);
  *drift += slope;
  r->drift = *drift;
  r->drift_sigma = std::sqrt(s2 / sxx);
  // The line fit over the segment offsets is not bounded by the coarse grid: segments that
  // disagree (a wrong local peak, motion that fixes the offset poorly) can tilt it far
  // outside [-max_drift, max_drift] (the robot_arm_real logs gave -1028 +- 420 ppm against
  // +-500). An answer outside the searched range is refused, never returned or clamped.
  if (!(std::abs(*drift) <= o.max_drift)) {
    const auto [lo, hi] = std::minmax_element(taus.begin(), taus.end());
    std::ostringstream msg;
    msg << "the drift fit over " << k << " segments gave " << *drift * 1e6 << " ppm (std "
        << r->drift_sigma * 1e6 << " ppm), outside the searched +-" << o.max_drift * 1e6
        << " ppm: the segment offsets (" << *lo << " .. " << *hi
        << " s) do not determine a drift in that range; widen max_drift if the clocks "
           "really drift that much, else estimate the offset alone";
    return Error{ErrorCode::kAmbiguous, msg.str()};
  }
  *residual_drift = 3 * r->drift_sigma;  // the second pass searches +-3 sigma of the fit
  r->offset_sigma = std::sqrt(s2 * (1.0 / k + (s0 - mt) * (s0 - mt) / sxx));
  r->segments_used = static_cast<int>(k);
  r->segment_times = ts;
  r->segment_offsets = taus;
  *pred = std::lround((my + slope * (s0 - mt) - (a.origin - b.origin)) / o.step);
  return std::nullopt;
}

// Segment fit on the grid stretched by the current drift d_c: the local offset there is
// tau + (d - d_c)(s - s0), so the slope of tau_k over c_k is the drift correction. Two passes:
// the second runs on a grid that is nearly unstretched relative to the data, where a
// segment's offset no longer depends on where its signal energy sits within the segment.
// Then the whole-overlap ZNCC peak on the grid stretched by the refined drift into *pk, *b.
std::optional<Error> refine_drift(const Context& ctx, const SampledSignal& a, SampledSignal* b,
                                  double drift, double residual_drift, std::size_t min_overlap,
                                  Peak* pk, TimeAlignment* r) {
  const TimeAlignmentOptions& o = ctx.o;
  long pred = pk->lag;
  for (int pass = 0; pass < 2; ++pass) {
    if (auto e = drift_fit_pass(a, *b, o, &drift, &residual_drift, &pred, r)) return e;
    *b = sample(ctx, ctx.eye, drift);
  }
  std::vector<double> cl;
  for (long L = pred - 3; L <= pred + 3; ++L) cl.push_back(zncc_direct(a, *b, L, min_overlap));
  *pk = find_peak(cl, pred - 3, a, *b, min_overlap, o.lobe_drop);
  if (pk->at_edge || !std::isfinite(pk->value)) {
    return Error{ErrorCode::kNotConverged, "drift refinement moved the peak out of its window"};
  }
  r->peak = pk->value;
  r->peak_curvature = pk->curvature / (o.step * o.step);
  r->overlap_samples = pk->overlap;
  return std::nullopt;
}

// Without drift: the spread of the segment offsets around the peak gives the offset's sigma.
void offset_spread(const SampledSignal& a, const SampledSignal& b, const Peak& pk,
                   const TimeAlignmentOptions& o, TimeAlignment* r) {
  std::vector<double> ts, taus;
  segment_offsets(a, b, pk.lag, o, 0.0, 0.0, &ts, &taus);
  const std::size_t k = ts.size();
  r->segments_used = static_cast<int>(k);
  if (k >= 3) {
    const double m = std::accumulate(taus.begin(), taus.end(), 0.0) / k;
    double ss = 0;
    for (double x : taus) ss += (x - m) * (x - m);
    r->offset_sigma = std::sqrt(ss / (k - 1) / k);
  } else {
    r->offset_sigma = kNaN;
  }
  r->drift_sigma = kNaN;
  r->segment_times = ts;
  r->segment_offsets = taus;
}

// The alignment on one invariant; pre: its signals at stretch 0 when already sampled.
Result<TimeAlignment> align_with_signal(const PoseStream& hand, const PoseStream& eye,
                                        const TimeAlignmentOptions& o, InvariantSignal signal,
                                        const Signals* pre = nullptr) {
  const Context ctx{hand, eye, o, signal};
  const SampledSignal a = pre ? pre->hand : sample(ctx, hand, 0);
  const SampledSignal b0 = pre ? pre->eye : sample(ctx, eye, 0);
  const std::string name = signal_name(signal);
  const Result<std::size_t> overlap = check_signals(a, b0, name, o);
  if (!overlap.ok()) return overlap.error();
  const std::size_t min_overlap = *overlap;
  long lag_min = 0, lag_max = 0;
  if (!lag_range(a, b0, o, &lag_min, &lag_max)) {
    return Error{ErrorCode::kTooFewSamples, "no lag of the searched offset range overlaps"};
  }

  // Coarse search: drift = 0, or the best of a drift grid.
  double drift = 0, residual_drift = 0;
  SampledSignal b = b0;
  std::vector<double> c;
  if (o.estimate_drift) {
    drift_grid_search(a, b0, lag_min, lag_max, o, &c, &drift, &residual_drift);
    if (drift != 0) b = sample(ctx, eye, drift);
  } else {
    c = zncc_search(a, b, lag_min, lag_max, min_overlap, o.fft_threshold);
  }
  Peak pk = find_peak(c, lag_min, a, b, min_overlap, o.lobe_drop);
  if (auto e = check_peak(pk, a, b, name, min_overlap, o)) return *e;

  TimeAlignment r;
  r.signal = signal;
  r.reference_time = eye.front();
  r.peak = pk.value;
  r.second_peak = pk.second;
  r.peak_ratio = std::max(pk.second, 0.0) / pk.value;
  r.peak_curvature = pk.curvature / (o.step * o.step);
  r.overlap_samples = pk.overlap;
  if (o.estimate_drift) {
    if (auto e = refine_drift(ctx, a, &b, drift, residual_drift, min_overlap, &pk, &r)) return *e;
  } else {
    offset_spread(a, b, pk, o, &r);
  }
  r.offset = a.origin - b.origin + (static_cast<double>(pk.lag) + pk.delta) * o.step;
  if (o.refinement == PeakRefinement::kContinuous) {
    r.offset = continuous_refine(ctx, b, r.offset);
  }
  return r;
}

// Both invariants of a stream from one pass: {rotation, translation}, each as
// sample_invariant_signal(stream, signal, o.window, o.step, o.max_gap, o.max_gap_factor).
std::pair<SampledSignal, SampledSignal> sample_both(const PoseStream& stream,
                                                    const TimeAlignmentOptions& o) {
  SampledSignal rot, tra;
  rot.origin = tra.origin = stream.front();
  rot.step = tra.step = o.step;
  InvariantSampler sampler(stream, InvariantSignal::kRotation, o.window, o.max_gap,
                           o.max_gap_factor);
  for (std::size_t i = 0;; ++i) {
    const double s = rot.origin + static_cast<double>(i) * o.step;  // h = step / (1 + 0)
    if (s + o.window > stream.back()) break;
    double g = 0, t = 0;
    const bool ok = sampler.at(s, &g, &t);
    rot.value.push_back(ok ? g : 0.0);
    tra.value.push_back(ok ? t : 0.0);
    rot.valid.push_back(ok ? 1 : 0);
  }
  tra.valid = rot.valid;
  return {std::move(rot), std::move(tra)};
}

}  // namespace

SampledSignal sample_invariant_signal(const PoseStream& stream, InvariantSignal signal,
                                      double window, double step, double max_gap,
                                      double max_gap_factor, double stretch) {
  stream.validate();
  require_positive(window, "window");
  require_positive(step, "step");
  if (!(max_gap >= 0) || !std::isfinite(max_gap)) {
    throw InvalidArgument("time alignment: max_gap must be finite and >= 0");
  }
  require_positive(max_gap_factor, "max_gap_factor");
  if (!(std::abs(stretch) < 0.1)) throw InvalidArgument("time alignment: |stretch| must be < 0.1");
  if (signal == InvariantSignal::kAuto) signal = InvariantSignal::kRotation;
  SampledSignal out;
  out.origin = stream.front();
  out.step = step;
  InvariantSampler sampler(stream, signal, window, max_gap, max_gap_factor);
  const double h = step / (1.0 + stretch);
  for (std::size_t i = 0;; ++i) {
    const double s = out.origin + static_cast<double>(i) * h;
    if (s + window > stream.back()) break;
    double g = 0;
    const bool ok = sampler.at(s, &g);
    out.value.push_back(ok ? g : 0.0);
    out.valid.push_back(ok ? 1 : 0);
  }
  return out;
}

std::vector<double> zncc_lags(const SampledSignal& hand, const SampledSignal& eye, long lag_min,
                              long lag_max, std::size_t min_overlap, bool use_fft) {
  if (hand.value.size() != hand.valid.size() || eye.value.size() != eye.valid.size()) {
    throw InvalidArgument("zncc_lags: value and valid sizes differ");
  }
  if (lag_min > lag_max) throw InvalidArgument("zncc_lags: lag_min > lag_max");
  if (hand.value.empty() || eye.value.empty()) {
    return std::vector<double>(static_cast<std::size_t>(lag_max - lag_min + 1), -kInf);
  }
  if (use_fft) return zncc_fft(hand, eye, lag_min, lag_max, min_overlap);
  std::vector<double> c(static_cast<std::size_t>(lag_max - lag_min + 1));
  for (long L = lag_min; L <= lag_max; ++L) {
    c[static_cast<std::size_t>(L - lag_min)] = zncc_direct(hand, eye, L, min_overlap);
  }
  return c;
}

Result<TimeAlignment> estimate_time_offset(const PoseStream& hand_in, const PoseStream& eye_in,
                                           const TimeAlignmentOptions& options) {
  hand_in.validate();
  eye_in.validate();
  validate_options(options);
  if (!(options.outlier_threshold >= 0) || !std::isfinite(options.outlier_threshold)) {
    throw InvalidArgument("time alignment: outlier_threshold must be finite and >= 0");
  }
  // Copies of the streams are made only when a pose is rejected: on long logs the hand stream is
  // the largest allocation of calibrate.
  PoseStream hand_clean, eye_clean;
  std::vector<std::size_t> hand_removed, eye_removed;
  if (options.outlier_threshold > 0) {
    side_by_side(
        options.threads,
        [&] {
          hand_removed = outlier_pose_indices(hand_in, options.outlier_threshold, options.max_gap,
                                              options.max_gap_factor);
          if (!hand_removed.empty()) hand_clean = without_samples(hand_in, hand_removed);
        },
        [&] {
          eye_removed = outlier_pose_indices(eye_in, options.outlier_threshold, options.max_gap,
                                             options.max_gap_factor);
          if (!eye_removed.empty()) eye_clean = without_samples(eye_in, eye_removed);
        });
  }
  const std::size_t eye_out = eye_removed.size();
  const PoseStream& hand = hand_removed.empty() ? hand_in : hand_clean;
  const PoseStream& eye = eye_removed.empty() ? eye_in : eye_clean;
  Result<TimeAlignment> result = [&]() -> Result<TimeAlignment> {
    if (options.signal != InvariantSignal::kAuto) {
      return align_with_signal(hand, eye, options, options.signal);
    }
    // kAuto: both invariants; the rotation angle is exact, |t| only for little rotation, so with
    // real rotation the rotation signal correlates better and wins on the peak value.
    std::pair<SampledSignal, SampledSignal> hs, es;
    side_by_side(
        options.threads, [&] { hs = sample_both(hand, options); },
        [&] { es = sample_both(eye, options); });
    const Signals rot_signals{std::move(hs.first), std::move(es.first)};
    const Signals tra_signals{std::move(hs.second), std::move(es.second)};
    Result<TimeAlignment> rot =
        align_with_signal(hand, eye, options, InvariantSignal::kRotation, &rot_signals);
    Result<TimeAlignment> tra =
        align_with_signal(hand, eye, options, InvariantSignal::kTranslation, &tra_signals);
    if (rot.ok() && tra.ok()) return rot->peak >= tra->peak ? rot : tra;
    if (rot.ok()) return rot;
    if (tra.ok()) return tra;
    return Error{rot.error().code, rot.error().message + "; " + tra.error().message};
  }();
  if (result.ok()) {
    result->hand_outliers = hand_removed.size();
    result->hand_outlier_index = std::move(hand_removed);
    result->eye_outliers = eye_out;
    // s0 is the first stamp of the eye log as given, even if that pose was an outlier.
    if (result->reference_time != eye_in.front()) {
      result->offset += result->drift * (eye_in.front() - result->reference_time);
      result->reference_time = eye_in.front();
    }
  }
  return result;
}

}  // namespace axxb::invariants
