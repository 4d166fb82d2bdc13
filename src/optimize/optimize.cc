// `legipulate optimize` (optimize.h): CMA-ES or xNES from pagmo2 over a behaviour's figures, each
// generation's candidates run as one batch (RunBatch: the workers, resume) on the training set.
//
// pagmo 2.18's cmaes and xnes evaluate a generation's candidates one by one, through the problem
// (no bfe), but draw them all before the first is evaluated. So a generation is evolved twice: a
// copy of the algorithm (its state and random stream) draws the candidates against a problem that
// only notes them, the batch runs them all at once, and the algorithm itself then evolves against
// a problem that looks their fitness up: the same draws, now scored.
#include "legi/optimize/optimize.h"

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "history.h"
#include "legi/batch/batch.h"
#include "legi/common/error.h"

namespace legi::optimize {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// what the problem does with a candidate: note it (the draw) or look its fitness up (the score)
struct Evaluations {
  bool noting = true;
  std::vector<pagmo::vector_double> noted;
  std::map<pagmo::vector_double, double> fitness;  // pagmo minimises: minus the fitness
};

// the search space: each parameter's range mapped onto [0, 1]
struct Problem {
  std::shared_ptr<Evaluations> e;
  unsigned dim = 1;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    if (e->noting) {
      e->noted.push_back(x);
      return {0.0};
    }
    auto it = e->fitness.find(x);
    if (it == e->fitness.end()) throw std::logic_error("optimize: a candidate drawn twice differs");
    return {it->second};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(dim, 0.0), pagmo::vector_double(dim, 1.0)};
  }
};

pagmo::algorithm Algorithm(const OptimizeOptions& o) {
  const unsigned seed = static_cast<unsigned>(o.seed);
  // one generation a call, remembering its state; no stop on tolerances (the budget decides)
  if (o.algorithm == "xnes") return pagmo::algorithm{pagmo::xnes(1, -1, -1, -1, o.sigma0, 0, 0, true, true, seed)};
  return pagmo::algorithm{pagmo::cmaes(1, -1, -1, -1, -1, o.sigma0, 0, 0, true, true, seed)};
}

}  // namespace

namespace {

int Optimize(const OptimizeOptions& o) {
  Plan plan = MakePlan(o);  // everything checked; throws InputError before anything is written
  PrepareFolder(plan);
  // generation 0: the behaviour as it is, CMA-ES's starting mean
  std::vector<std::vector<double>> x0{plan.base_x};
  History history(plan);
  std::vector<double> f0 = EvaluateGeneration(plan, 0, x0, &history);
  auto e = std::make_shared<Evaluations>();
  pagmo::problem prob{Problem{e, static_cast<unsigned>(plan.params.size())}};
  pagmo::population pop(prob, 0, static_cast<unsigned>(o.seed));
  for (int i = 0; i < o.population; ++i) pop.push_back(plan.base_x, {-f0[0]});
  pagmo::algorithm algo = Algorithm(o);
  for (int g = 1; g <= o.generations; ++g) {
    // the draw, on copies
    e->noting = true;
    e->noted.clear();
    pagmo::algorithm draw = algo;
    pagmo::population drawn = pop;
    drawn = draw.evolve(drawn);
    std::vector<std::vector<double>> xs(e->noted.begin(), e->noted.end());
    // the scores: one batch, then the same draws looked up
    std::vector<double> f = EvaluateGeneration(plan, g, xs, &history);
    e->fitness.clear();
    for (size_t i = 0; i < xs.size(); ++i) e->fitness[xs[i]] = -f[i];
    e->noting = false;
    pop = algo.evolve(pop);
    std::fprintf(stderr, "optimize: generation %d/%d: best %.4f, best so far %.4f\n", g,
                 o.generations, *std::max_element(f.begin(), f.end()), history.BestFitness());
  }
  WriteBest(plan, history);
  return 0;
}

}  // namespace

int RunOptimize(const OptimizeOptions& o) {
  try {
    return Optimize(o);
  } catch (const Stopped& s) {
    std::fprintf(stderr, "optimize: stopped (%d); --resume goes on from here\n", s.code);
    return s.code;
  }
}

}  // namespace legi::optimize
