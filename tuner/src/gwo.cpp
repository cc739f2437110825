// See fopid/tuner/gwo.hpp.
#include "fopid/tuner/gwo.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include <pagmo/problem.hpp>

#include "fopid/tuner/parallel.hpp"

namespace fopid::tuner {
namespace {

struct Leaders {
  pagmo::vector_double x[3];
  double f[3];
};

// The three best of the current leaders (first `have` of them valid) and the pack.
void update_leaders(Leaders& leaders, int& have, const std::vector<pagmo::vector_double>& xs,
                    const std::vector<double>& fs) {
  struct Candidate {
    double f;
    int order;
    const pagmo::vector_double* x;
  };
  std::vector<Candidate> all;
  all.reserve(3 + xs.size());
  const Leaders old = leaders;
  for (int k = 0; k < have; ++k) all.push_back({old.f[k], k, &old.x[k]});
  for (std::size_t i = 0; i < xs.size(); ++i) {
    all.push_back({fs[i], 3 + static_cast<int>(i), &xs[i]});
  }
  std::sort(all.begin(), all.end(), [](const Candidate& l, const Candidate& r) {
    // NaN fitness sorts last.
    const bool ln = std::isnan(l.f), rn = std::isnan(r.f);
    if (ln != rn) return rn;
    if (l.f != r.f) return l.f < r.f;
    return l.order < r.order;
  });
  have = std::min<int>(3, static_cast<int>(all.size()));
  for (int k = 0; k < have; ++k) {
    leaders.x[k] = *all[static_cast<std::size_t>(k)].x;
    leaders.f[k] = all[static_cast<std::size_t>(k)].f;
  }
}

}  // namespace

pagmo::population Gwo::evolve(pagmo::population pop) const {
  const pagmo::problem& prob = pop.get_problem();
  if (prob.get_nobj() != 1 || prob.get_nc() != 0) {
    throw std::invalid_argument("Gwo: needs a single-objective unconstrained problem");
  }
  if (pop.size() < 3) throw std::invalid_argument("Gwo: needs at least 3 wolves");
  const auto [lb, ub] = prob.get_bounds();
  const std::size_t n = pop.size();
  const std::size_t dim = lb.size();
  std::vector<pagmo::vector_double> xs = pop.get_x();
  std::vector<double> fs(n);
  for (std::size_t i = 0; i < n; ++i) fs[i] = pop.get_f()[i][0];

  Leaders leaders;
  int have = 0;
  update_leaders(leaders, have, xs, fs);
  auto notify = [&](unsigned iteration, double a) {
    if (!options_.observer) return;
    GwoIteration info;
    info.iteration = iteration;
    info.a = a;
    info.fevals = prob.get_fevals();
    info.positions = &xs;
    info.fitness = &fs;
    for (int k = 0; k < 3; ++k) {
      info.leader_x[k] = leaders.x[k];
      info.leader_f[k] = leaders.f[k];
    }
    options_.observer(info);
  };
  notify(0, 2.0);

  std::mt19937 rng(options_.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const ParallelBfe bfe{options_.threads};
  const unsigned generations = options_.generations;
  pagmo::vector_double batch(n * dim);
  for (unsigned t = 0; t < generations; ++t) {
    if (options_.stop && options_.stop->load()) break;
    const double a = 2.0 - 2.0 * static_cast<double>(t) / static_cast<double>(generations);
    // Synchronous move of the whole pack with the leaders of the last evaluation.
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t d = 0; d < dim; ++d) {
        double sum = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double r1 = uniform(rng);
          const double r2 = uniform(rng);
          const double A = 2.0 * a * r1 - a;
          const double C = 2.0 * r2;
          const double D = std::abs(C * leaders.x[k][d] - xs[i][d]);
          sum += leaders.x[k][d] - A * D;
        }
        batch[i * dim + d] = std::clamp(sum / 3.0, lb[d], ub[d]);
      }
    }
    const pagmo::vector_double f = bfe(prob, batch);
    prob.increment_fevals(n);
    for (std::size_t i = 0; i < n; ++i) {
      xs[i].assign(batch.begin() + static_cast<std::ptrdiff_t>(i * dim),
                   batch.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
      fs[i] = f[i];
      pop.set_xf(i, xs[i], {fs[i]});
    }
    update_leaders(leaders, have, xs, fs);
    notify(t + 1, a);
  }
  // Keep the best position seen in the population (the champion already is).
  return pop;
}

}  // namespace fopid::tuner
