// CSDP glue: builds CSDP's 1-based structures from SdpProblem, runs sdp() with explicit
// parameters and printlevel 0, copies the answer into Eigen and frees everything.
//
// Why not easy_sdp(): it calls initparams(), which reads "param.csdp" from the current
// directory when present (changing tolerances behind the caller's back) and returns
// printlevel 1 (CSDP then prints every iteration on stdout). CSDP 6.2 as shipped by Debian has
// no easy_sdp variant taking parameters, so the workspace set-up of easy_sdp (lib/easysdp.c:
// allocation, issparse flags, by-block cross links, makefill, sort_entries) is reproduced here
// with our own paramstruc. easy_sdp's checkc()/checkconstraints() are not called: they exit()
// the process on malformed input; the builder guarantees what they check (symmetric C by
// construction, every constraint non-empty, block sizes consistent).
#include "csdp_problem.h"

extern "C" {
#include <csdp/declarations.h>
}

#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <new>
#include <optional>
#include <sstream>

namespace axxb::solvers::detail {

namespace {

// One process-wide lock: CSDP is not re-entrant (see csdp_problem.h).
std::mutex& csdp_mutex() {
  static std::mutex m;
  return m;
}

template <typename T>
T* checked_calloc(std::size_t n) {
  void* p = std::calloc(n, sizeof(T));
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<T*>(p);
}

const char* return_code_meaning(int code) {
  switch (code) {
    case 1:
      return "primal infeasible";
    case 2:
      return "dual infeasible";
    case 4:
      return "maximum iterations reached";
    case 5:
      return "stuck at edge of primal feasibility";
    case 6:
      return "stuck at edge of dual feasibility";
    case 7:
      return "lack of progress";
    case 8:
      return "X, Z or O singular";
    case 9:
      return "NaN or Inf detected";
    default:
      return "unknown failure";
  }
}

// Everything CSDP allocates or is handed for one solve, released in the destructor on every
// path (exceptions included). The problem data and the solution (X, y, Z) are released with
// free_prob(); the workspace like easy_sdp releases it.
class CsdpRun {
 public:
  CsdpRun() = default;
  CsdpRun(const CsdpRun&) = delete;
  CsdpRun& operator=(const CsdpRun&) = delete;

  ~CsdpRun() {
    free_workspace();
    // free_prob frees y, a, C, X, Z and the constraint lists; free_mat tolerates a blockmatrix
    // whose blocks pointer is null only if nblocks is 0, so blocks are set before data.
    free_prob(n, k, C, a, constraints, X, y, Z);
  }

  int n = 0;  // total order of X
  int k = 0;  // number of constraints
  blockmatrix C{0, nullptr};
  double* a = nullptr;
  constraintmatrix* constraints = nullptr;
  blockmatrix X{0, nullptr}, Z{0, nullptr};
  double* y = nullptr;

  // Workspace of sdp(), as in easy_sdp.
  bool workspace = false;
  constraintmatrix fill{nullptr};
  blockmatrix work1{}, work2{}, work3{}, bestx{}, bestz{}, Zi{}, dZ{}, dX{}, cholxinv{}, cholzinv{};
  double *workvec[8] = {}, *diagO = nullptr, *Fp = nullptr, *O = nullptr, *dy = nullptr,
         *dy1 = nullptr, *rhs = nullptr, *besty = nullptr;
  sparseblock** byblocks = nullptr;

  void alloc_workspace() {
    alloc_mat(C, &work1);
    alloc_mat(C, &work2);
    alloc_mat(C, &work3);
    alloc_mat_packed(C, &bestx);
    alloc_mat_packed(C, &bestz);
    alloc_mat_packed(C, &cholxinv);
    alloc_mat_packed(C, &cholzinv);
    alloc_mat(C, &Zi);
    alloc_mat(C, &dZ);
    alloc_mat(C, &dX);
    workspace = true;
    const std::size_t nk = static_cast<std::size_t>(std::max(n, k)) + 1;
    for (double*& w : workvec) w = checked_calloc<double>(nk);
    diagO = checked_calloc<double>(nk);
    besty = checked_calloc<double>(k + 1);
    rhs = checked_calloc<double>(k + 1);
    dy = checked_calloc<double>(k + 1);
    dy1 = checked_calloc<double>(k + 1);
    Fp = checked_calloc<double>(k + 1);
    // Leading dimension of O as easy_sdp picks it (odd, for cache behaviour).
    const std::size_t ldam = (k % 2 == 0) ? k + 1 : k;
    O = checked_calloc<double>(ldam * ldam);
    byblocks = checked_calloc<sparseblock*>(C.nblocks + 1);
  }

 private:
  void free_workspace() {
    if (workspace) {
      free_mat(work1);
      free_mat(work2);
      free_mat(work3);
      free_mat_packed(bestx);
      free_mat_packed(bestz);
      free_mat_packed(cholxinv);
      free_mat_packed(cholzinv);
      free_mat(Zi);
      free_mat(dZ);
      free_mat(dX);
    }
    for (double* w : workvec) std::free(w);
    std::free(diagO);
    std::free(besty);
    std::free(rhs);
    std::free(dy);
    std::free(dy1);
    std::free(Fp);
    std::free(O);
    std::free(byblocks);
    sparseblock* p = fill.blocks;
    while (p != nullptr) {
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      sparseblock* next = p->next;
      std::free(p);
      p = next;
    }
  }
};

}  // namespace

SdpProblem::SdpProblem(std::vector<int> block_sizes) : sizes_(std::move(block_sizes)) {
  if (sizes_.empty()) throw InvalidArgument("SdpProblem: no blocks");
  for (int s : sizes_) {
    if (s < 1) throw InvalidArgument("SdpProblem: block size " + std::to_string(s) + " < 1");
  }
}

int SdpProblem::add_constraint(double rhs) {
  rhs_.push_back(rhs);
  constraints_.emplace_back();
  return static_cast<int>(rhs_.size()) - 1;
}

void SdpProblem::check_index(int b, int i, int j) const {
  if (b < 0 || b >= static_cast<int>(sizes_.size()) || i < 0 || j < 0 || i >= sizes_[b] ||
      j >= sizes_[b]) {
    throw InvalidArgument("SdpProblem: entry (" + std::to_string(i) + ", " + std::to_string(j) +
                          ") of block " + std::to_string(b) + " out of range");
  }
}

// CSDP stores the upper triangle of each constraint block; an entry v at (i, j), i < j, stands
// for v at (i, j) and (j, i).
void SdpProblem::add_constraint_entry(int k, int b, int i, int j, double v) {
  if (k < 0 || k >= num_constraints()) {
    throw InvalidArgument("SdpProblem: no constraint " + std::to_string(k));
  }
  check_index(b, i, j);
  constraints_[k][b][{std::min(i, j), std::max(i, j)}] += v;
}

void SdpProblem::add_objective_entry(int b, int i, int j, double v) {
  check_index(b, i, j);
  objective_[b][{std::min(i, j), std::max(i, j)}] += v;
}

namespace {

using BlockEntries = std::map<std::pair<int, int>, double>;  // (i, j), i <= j -> value

// A constraint without entries names a variable the data do not involve; CSDP would exit() the
// process on it.
std::optional<Error> empty_constraint(const std::vector<std::map<int, BlockEntries>>& constraints) {
  for (std::size_t kk = 0; kk < constraints.size(); ++kk) {
    bool any = false;
    for (const auto& [b, e] : constraints[kk]) any = any || !e.empty();
    if (!any) {
      return Error{ErrorCode::kSolverFailure,
                   "SDP constraint " + std::to_string(kk) +
                       " has no entry (a variable the data do not involve); CSDP cannot run"};
    }
  }
  return std::nullopt;
}

// C: 1-based block array; dense blocks in column-major (Fortran) order, ijtok(i, j, n).
void fill_objective(const std::vector<int>& sizes, const std::map<int, BlockEntries>& objective,
                    CsdpRun* run) {
  const int nb = static_cast<int>(sizes.size());
  run->C.blocks = checked_calloc<blockrec>(nb + 1);
  run->C.nblocks = nb;
  for (int b = 0; b < nb; ++b) {
    blockrec& r = run->C.blocks[b + 1];
    r.blockcategory = MATRIX;
    r.blocksize = sizes[b];
    r.data.mat = checked_calloc<double>(static_cast<std::size_t>(sizes[b]) * sizes[b]);
  }
  for (const auto& [b, entries] : objective) {
    const int s = sizes[b];
    for (const auto& [ij, v] : entries) {
      const int i = ij.first + 1, j = ij.second + 1;
      run->C.blocks[b + 1].data.mat[ijtok(i, j, s)] = v;
      run->C.blocks[b + 1].data.mat[ijtok(j, i, s)] = v;
    }
  }
}

// The right-hand sides a and the constraint matrices as CSDP's sparse block lists (upper
// triangle, 1-based).
void fill_constraints(const std::vector<int>& sizes, const std::vector<double>& rhs,
                      const std::vector<std::map<int, BlockEntries>>& constraints, CsdpRun* run) {
  const int m = run->k;
  run->a = checked_calloc<double>(m + 1);
  for (int kk = 0; kk < m; ++kk) run->a[kk + 1] = rhs[kk];

  run->constraints = checked_calloc<constraintmatrix>(m + 1);
  for (int kk = 0; kk < m; ++kk) {
    // Prepend blocks in reverse order so that each list runs in increasing block number.
    for (auto it = constraints[kk].rbegin(); it != constraints[kk].rend(); ++it) {
      const int b = it->first;
      const BlockEntries& e = it->second;
      if (e.empty()) continue;
      sparseblock* p = checked_calloc<sparseblock>(1);
      p->next = run->constraints[kk + 1].blocks;
      run->constraints[kk + 1].blocks = p;  // owned by the list from here on
      const int ne = static_cast<int>(e.size());
      p->entries = checked_calloc<double>(ne + 1);
      p->iindices = checked_calloc<int>(ne + 1);
      p->jindices = checked_calloc<int>(ne + 1);
      p->numentries = ne;
      p->blocknum = b + 1;
      p->blocksize = sizes[b];
      p->constraintnum = kk + 1;
      int q = 1;
      for (const auto& [ij, v] : e) {
        p->iindices[q] = ij.first + 1;
        p->jindices[q] = ij.second + 1;
        p->entries[q] = v;
        ++q;
      }
    }
  }
}

// Sparsity flags and cross links (each block to the same block of the next constraint that has
// one), as in easy_sdp; its 0.125 and 5 entries are CSDP's hand-tuned constants.
void link_constraint_blocks(CsdpRun* run) {
  constexpr double kCsdpSparsityRatio = 0.125;
  const int m = run->k;
  const double dk = m;
  for (int kk = 1; kk <= m; ++kk) {
    for (sparseblock* p = run->constraints[kk].blocks; p != nullptr; p = p->next) {
      const double ne = p->numentries, bs = p->blocksize;
      p->issparse =
          (dk * dk * ne * ne > kCsdpSparsityRatio * dk * bs * bs * bs && p->numentries > 5) ? 0 : 1;
      p->nextbyblock = nullptr;
    }
  }
  for (int kk = 1; kk <= m; ++kk) {
    for (sparseblock* p = run->constraints[kk].blocks; p != nullptr; p = p->next) {
      if (p->nextbyblock != nullptr) continue;
      sparseblock* prev = nullptr;
      for (int jj = kk + 1; jj <= m; ++jj) {
        for (sparseblock* q = run->constraints[jj].blocks; q != nullptr; q = q->next) {
          if (q->blocknum != p->blocknum) continue;
          if (prev == nullptr) {
            p->nextbyblock = q;
          } else {
            prev->nextbyblock = q;
          }
          q->nextbyblock = nullptr;
          prev = q;
          break;
        }
      }
    }
  }
}

// Initial point, workspace, the first constraint block of each block number, the fill-in
// structure and sorted entries: the rest of easy_sdp's set-up before sdp().
void prepare_workspace(CsdpRun* run, int printlevel) {
  CsdpRun& r = *run;
  initsoln(r.n, r.k, r.C, r.a, r.constraints, &r.X, &r.y, &r.Z);
  r.alloc_workspace();
  for (int kk = 1; kk <= r.k; ++kk) {
    for (sparseblock* p = r.constraints[kk].blocks; p != nullptr; p = p->next) {
      if (r.byblocks[p->blocknum] == nullptr) r.byblocks[p->blocknum] = p;
    }
  }
  makefill(r.k, r.C, r.constraints, &r.fill, r.work1, printlevel);
  sort_entries(r.k, r.C, r.constraints);
}

// CSDP's documented defaults (initparams() without param.csdp), with the caller's tolerances
// and iteration limit.
paramstruc csdp_parameters(const SdpOptions& options) {
  paramstruc params;
  params.axtol = options.axtol;
  params.atytol = options.atytol;
  params.objtol = options.objtol;
  params.pinftol = 1e8;
  params.dinftol = 1e8;
  params.maxiter = options.maxiter;
  params.minstepfrac = 0.90;
  params.maxstepfrac = 0.97;
  params.minstepp = 1e-8;
  params.minstepd = 1e-8;
  params.usexzgap = 1;
  params.tweakgap = 0;
  params.affine = 0;
  params.perturbobj = 1;
  params.fastmode = 0;
  return params;
}

// The answer copied out of CSDP's 1-based blocks into Eigen.
SdpSolution copy_solution(const CsdpRun& run, const std::vector<int>& sizes, int ret, double pobj,
                          double dobj, const SdpOptions& options) {
  SdpSolution out;
  out.return_code = ret;
  out.iterations_limit = options.maxiter;
  out.primal_objective = pobj;
  out.dual_objective = dobj;
  out.relative_gap = (dobj - pobj) / (1 + std::abs(dobj) + std::abs(pobj));
  out.y.resize(run.k);
  for (int kk = 0; kk < run.k; ++kk) out.y(kk) = run.y[kk + 1];
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    const int s = sizes[b];
    out.X.push_back(Eigen::Map<const Eigen::MatrixXd>(run.X.blocks[b + 1].data.mat, s, s));
    out.Z.push_back(Eigen::Map<const Eigen::MatrixXd>(run.Z.blocks[b + 1].data.mat, s, s));
  }
  return out;
}

}  // namespace

Result<SdpSolution> SdpProblem::solve(const SdpOptions& options) const {
  const int m = num_constraints();
  if (m == 0) throw InvalidArgument("SdpProblem: no constraints");
  if (std::optional<Error> e = empty_constraint(constraints_)) return *e;

  std::lock_guard<std::mutex> lock(csdp_mutex());
  CsdpRun run;
  run.k = m;
  for (int s : sizes_) run.n += s;
  fill_objective(sizes_, objective_, &run);
  fill_constraints(sizes_, rhs_, constraints_, &run);
  link_constraint_blocks(&run);
  const int printlevel = 0;  // quiet: CSDP prints nothing
  prepare_workspace(&run, printlevel);
  const paramstruc params = csdp_parameters(options);

  double pobj = 0, dobj = 0;
  const int ret = sdp(run.n, run.k, run.C, run.a, 0.0, run.constraints, run.byblocks, run.fill,
                      run.X, run.y, run.Z, run.cholxinv, run.cholzinv, &pobj, &dobj, run.work1,
                      run.work2, run.work3, run.workvec[0], run.workvec[1], run.workvec[2],
                      run.workvec[3], run.workvec[4], run.workvec[5], run.workvec[6],
                      run.workvec[7], run.diagO, run.bestx, run.besty, run.bestz, run.Zi, run.O,
                      run.rhs, run.dZ, run.dX, run.dy, run.dy1, run.Fp, printlevel, params);
  // 0: solved; 3: solved to reduced accuracy (accepted, see csdp_problem.h).
  if (ret != 0 && ret != 3) {
    std::ostringstream msg;
    msg << "CSDP failed with return code " << ret << " (" << return_code_meaning(ret)
        << "); primal objective " << pobj << ", dual objective " << dobj;
    return Error{ErrorCode::kSolverFailure, msg.str()};
  }
  return copy_solution(run, sizes_, ret, pobj, dobj, options);
}

}  // namespace axxb::solvers::detail
