// OMPL's RRTConnect, PRM and KPIECE1 on a benchmark problem, seeded and deterministic under a
// collision-check budget.
//
// Seeding. Every ompl::RNG made without a seed takes the next seed of OMPL's process-wide seed
// generator, and some are out of reach (KPIECE1's discretization keeps a private one). OMPL 1.5's
// RNG::setSeed re-seeds that generator even after seeds were handed out (it logs an error, which
// is silenced here, and re-seeds all the same). So each run, under one process-wide lock, re-seeds
// the generator from the run's seed and then builds everything that draws a seed: the space, its
// samplers, the planner and its samplers (allocated up front, so that solve() draws none). The
// seeds a run's RNGs get then depend on the run's seed only, whatever other threads do.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>
#include <mutex>

#include "posture/bench_planning.hpp"

#ifdef POSTURE_WITH_OMPL
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#endif

namespace posture::bench {

#ifdef POSTURE_WITH_OMPL
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::uint_fast32_t seed32(std::uint64_t s) { return std::uint_fast32_t((s ^ (s >> 32)) & 0xffffffffULL) | 1U; }

class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed32(seed));
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed32(seed));
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
    sampler_ = si_->allocStateSampler();
  }
};

class SeededKPIECE : public og::KPIECE1 {
 public:
  SeededKPIECE(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::KPIECE1(si) {
    rng_.setLocalSeed(seed32(seed));
    sampler_ = si_->allocStateSampler();
  }
};

/// Motion checks at the suite's resolution, measured as ours are: ceil(largest joint change /
/// 0.05 rad) samples (OMPL's DiscreteMotionValidator counts by the state space's L2 distance, so
/// it took up to sqrt(d) times as many samples as our motion checks on the same motion). The same
/// order as DiscreteMotionValidator: the end state, then bisection; with lastValid, from the start
/// on.
///
/// With a certifier (the suite's certified motion checks, bench_sweep.hpp), the same samples are
/// proved free or checked as our methods' motions are: a sample a measured neighbour's distance
/// covers under the swept bound is not checked. The answer is the same.
class MaxNormMotionValidator : public ob::MotionValidator {
 public:
  MaxNormMotionValidator(const ob::SpaceInformationPtr& si, double resolution, const OmplCertifier* cert,
                         std::function<std::pair<bool, Clearances>(const Eigen::VectorXd&, const Clearances&)> measure)
      : ob::MotionValidator(si), resolution_(resolution), cert_(cert), measure_(std::move(measure)) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (cert_) {
      const Eigen::VectorXd a = vec(s1), b = vec(s2);
      const int n = samples(s1, s2);
      const Clearances step = cert_->bound.displacement(b - a) / double(n);
      const bool ok = certified_motion(n, step, cert_->known(a), Clearances::Constant(step.size(), std::numeric_limits<double>::quiet_NaN()),
                                       /*check_0=*/false, /*check_n=*/true,
                                       [&](int i, const Clearances& need) { return measure_(a + (b - a) * (double(i) / n), need); });
      ok ? ++valid_ : ++invalid_;
      return ok;
    }
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    const int n = samples(s1, s2);
    ob::State* test = si_->allocState();
    bool ok = true;
    std::vector<std::pair<int, int>> spans{{0, n}};
    for (std::size_t k = 0; ok && k < spans.size(); ++k) {
      const auto [lo, hi] = spans[k];
      if (hi - lo < 2) continue;
      const int mid = (lo + hi) / 2;
      si_->getStateSpace()->interpolate(s1, s2, double(mid) / n, test);
      ok = si_->isValid(test);
      spans.push_back({lo, mid});
      spans.push_back({mid, hi});
    }
    si_->freeState(test);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    const int n = samples(s1, s2);
    ob::State* test = si_->allocState();
    bool ok = true;
    // Certified: the last measured (or proved) sample's certificate, and how many samples back it is.
    const Eigen::VectorXd a = vec(s1), b = vec(s2);
    const Clearances step = cert_ ? Clearances(cert_->bound.displacement(b - a) / double(n)) : Clearances(Clearances::Zero(1));
    Clearances known = cert_ ? cert_->known(a) : Clearances(Clearances::Constant(1, std::numeric_limits<double>::quiet_NaN()));
    int known_at = 0;
    for (int j = 1; j <= n && ok; ++j) {
      si_->getStateSpace()->interpolate(s1, s2, double(j) / n, test);
      // Proved free when every entry covers it (a NaN entry, unknown, covers nothing).
      if (cert_ && ((known.array() - (j - known_at) * step.array()) > kSweepMargin).all()) continue;
      bool free;
      if (cert_) {
        // Its certificate proves the samples after it, up to the motion's end (then all of it).
        const Clearances need = j == n ? Clearances::Constant(step.size(), std::numeric_limits<double>::infinity())
                                       : Clearances((kSweepMargin + (double(n - j) + 1e-3) * step.array()).matrix());
        const auto [f, d] = measure_(a + (b - a) * (double(j) / n), need);
        free = f;
        known = d;
        known_at = j;
      } else {
        free = si_->isValid(test);
      }
      if (!free) {
        ok = false;
        if (last.first) si_->getStateSpace()->interpolate(s1, s2, double(j - 1) / n, last.first);
        last.second = double(j - 1) / n;
      }
    }
    si_->freeState(test);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

 private:
  int samples(const ob::State* s1, const ob::State* s2) const {
    const auto* a = s1->as<ob::RealVectorStateSpace::StateType>();
    const auto* b = s2->as<ob::RealVectorStateSpace::StateType>();
    double m = 0;
    for (unsigned i = 0; i < si_->getStateDimension(); ++i) m = std::max(m, std::abs(b->values[i] - a->values[i]));
    return std::max(1, int(std::ceil(m / resolution_)));
  }
  Eigen::VectorXd vec(const ob::State* s) const {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    Eigen::VectorXd x(si_->getStateDimension());
    for (unsigned i = 0; i < si_->getStateDimension(); ++i) x[i] = v->values[i];
    return x;
  }
  double resolution_;
  const OmplCertifier* cert_;
  std::function<std::pair<bool, Clearances>(const Eigen::VectorXd&, const Clearances&)> measure_;  // counted, within the budget
};

/// PRM with the roadmap grown and checked in one thread: grow, expand, then look for a start–goal
/// connection, every `chunk` collision checks (OMPL's PRM checks in a parallel thread, which makes
/// the outcome depend on timing).
class SeededPRM : public og::PRM {
 public:
  SeededPRM(const ob::SpaceInformationPtr& si, std::uint64_t seed, const std::atomic<long>* checks)
      : og::PRM(si), checks_(checks) {
    rng_.setLocalSeed(seed32(seed));
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
    // PRM::setup sets the distance only on a structure it allocates itself.
    nn_->setDistanceFunction([this](const Vertex a, const Vertex b) { return distanceFunction(a, b); });
    sampler_ = si_->allocValidStateSampler();
    simpleSampler_ = si_->allocStateSampler();
  }
  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    checkValidity();
    while (const ob::State* st = pis_.nextStart()) startM_.push_back(addMilestone(si_->cloneState(st)));
    if (startM_.empty()) return ob::PlannerStatus::INVALID_START;
    while (const ob::State* st = pis_.nextGoal()) goalM_.push_back(addMilestone(si_->cloneState(st)));
    if (goalM_.empty()) return ob::PlannerStatus::INVALID_GOAL;
    if (!sampler_) sampler_ = si_->allocValidStateSampler();
    if (!simpleSampler_) simpleSampler_ = si_->allocStateSampler();
    ob::State* work = si_->allocState();
    std::vector<ob::State*> xstates(20);
    si_->allocStates(xstates);
    ob::PathPtr solution;
    bool found = false;
    while (!ptc && !found) {
      const long mark = checks_->load() + 32;
      ob::PlannerTerminationCondition chunk([&] { return ptc() || checks_->load() >= mark; });
      growRoadmap(chunk, work);
      const long mark2 = checks_->load() + 16;
      ob::PlannerTerminationCondition chunk2([&] { return ptc() || checks_->load() >= mark2; });
      expandRoadmap(chunk2, xstates);
      found = maybeConstructSolution(startM_, goalM_, solution);
    }
    si_->freeState(work);
    si_->freeStates(xstates);
    if (found) {
      pdef_->addSolutionPath(solution, false, 0.0, getName());
      return ob::PlannerStatus::EXACT_SOLUTION;
    }
    return ob::PlannerStatus::TIMEOUT;
  }

 private:
  const std::atomic<long>* checks_;
};

}  // namespace
#endif

bool have_ompl() {
#ifdef POSTURE_WITH_OMPL
  return true;
#else
  return false;
#endif
}

OmplOutcome run_ompl(const std::string& planner, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                     const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                     const std::function<bool(const Eigen::VectorXd&)>& valid, std::uint64_t seed,
                     const PlanningBudget& budget, const OmplCertifier* certifier) {
  OmplOutcome out;
#ifdef POSTURE_WITH_OMPL
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  static std::mutex seeding;
  std::unique_lock<std::mutex> seeded(seeding);
  ompl::RNG::setSeed(seed32(seed ^ 0x6f6d706cULL));
  const unsigned d = unsigned(lower.size());
  auto space = std::make_shared<ob::RealVectorStateSpace>(d);
  ob::RealVectorBounds bounds(d);
  for (unsigned i = 0; i < d; ++i) {
    bounds.setLow(i, lower[i]);
    bounds.setHigh(i, upper[i]);
  }
  space->setBounds(bounds);
  auto sampler_count = std::make_shared<std::uint64_t>(0);
  space->setStateSamplerAllocator([seed, sampler_count](const ob::StateSpace* s) {
    return std::make_shared<SeededSampler>(s, seed + 0x9e37ULL * ++*sampler_count);
  });
  // A fixed projection for KPIECE (the default one for > 2 dimensions is random).
  space->registerDefaultProjection(std::make_shared<ob::RealVectorOrthogonalProjectionEvaluator>(
      space.get(), std::vector<double>{(upper[0] - lower[0]) / 20, (upper[1] - lower[1]) / 20},
      std::vector<unsigned>{0, 1}));
  auto si = std::make_shared<ob::SpaceInformation>(space);
  std::atomic<long> checks{0};
  // With a certifier the checks are those it really makes (a state measured before is recalled).
  const Eigen::Index entries = certifier ? std::max<Eigen::Index>(1, certifier->bound.entries()) : 1;
  auto measure = [&](const Eigen::VectorXd& x, const Clearances& need) -> std::pair<bool, Clearances> {
    // Past the budget every state is refused unchecked: PRM connects a new milestone to its
    // neighbours before it looks at the termination condition again.
    if (checks.load() >= budget.checks) return {false, Clearances::Zero(entries)};
    if (!certifier) {
      ++checks;
      return {valid(x), Clearances::Constant(entries, std::numeric_limits<double>::quiet_NaN())};
    }
    const auto r = certifier->measure(x, need);
    checks.store(certifier->evaluations());
    return r;
  };
  si->setStateValidityChecker([&](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    Eigen::VectorXd x(d);
    for (unsigned i = 0; i < d; ++i) x[i] = v->values[i];
    return measure(x, Clearances::Constant(entries, std::numeric_limits<double>::infinity())).first;
  });
  si->setStateValidityCheckingResolution(0.05 / space->getMaximumExtent());
  si->setMotionValidator(std::make_shared<MaxNormMotionValidator>(si, 0.05, certifier, measure));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> s(space), g(space);
  for (unsigned i = 0; i < d; ++i) {
    s[i] = start[i];
    g[i] = goal[i];
  }
  pdef->setStartAndGoalStates(s, g, 1e-6);
  ob::PlannerPtr p;
  if (planner == "RRTConnect")
    p = std::make_shared<SeededRRTConnect>(si, seed);
  else if (planner == "PRM")
    p = std::make_shared<SeededPRM>(si, seed, &checks);
  else if (planner == "KPIECE1")
    p = std::make_shared<SeededKPIECE>(si, seed);
  else
    throw std::invalid_argument("unknown OMPL planner '" + planner + "'");
  p->setProblemDefinition(pdef);
  p->setup();
  seeded.unlock();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  ob::PlannerTerminationCondition ptc(
      [&] { return checks.load() >= budget.checks || elapsed() > budget.seconds; });
  const ob::PlannerStatus status = p->solve(ptc);
  out.seconds = elapsed();
  out.checks = checks.load();
  out.solved = status == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasExactSolution();
  if (pdef->hasSolution()) {
    auto path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
    for (const ob::State* st : path->getStates()) {
      const auto* v = st->as<ob::RealVectorStateSpace::StateType>();
      Eigen::VectorXd x(d);
      for (unsigned i = 0; i < d; ++i) x[i] = v->values[i];
      out.path.push_back(x);
    }
  }
#else
  (void)planner; (void)lower; (void)upper; (void)start; (void)goal; (void)valid; (void)seed; (void)budget; (void)certifier;
#endif
  return out;
}

}  // namespace posture::bench
