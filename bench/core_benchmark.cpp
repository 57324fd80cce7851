// Speed of the Zhou FNN and its combined learning, side by side with
// fuzzylite 6 evaluating the same 49-rule system (TSK, constant outputs,
// Minimum conjunction, WeightedAverage). Prints the ratios the goals name.
// fuzzylite is GPLv3: it is linked into this benchmark only.
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "core/combined_learner.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/mpc_force_controller.hpp"
#include "core/pi_feed_controller.hpp"
#include "core/fnn_defaults.hpp"
#include "core/fnn_network.hpp"
#include "core/forward_kernel.hpp"
#include "core/recursive_least_squares.hpp"

namespace {

using namespace cncfnn::core;

FnnShape shape_for(int inputs) {
  FnnShape s;
  s.inputs = inputs;
  return s;
}

FnnNetwork make_network(int inputs) {
  const FnnShape s = shape_for(inputs);
  return FnnNetwork(s, default_params(s, std::vector<double>(static_cast<std::size_t>(inputs), 1.0),
                                      std::vector<double>{1.0}));
}

/// Inputs cycling through the universe so that branches and caches see variety.
struct InputStream {
  std::vector<Eigen::VectorXd> xs;
  std::size_t i = 0;
  explicit InputStream(int n) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-6.5, 6.5);
    for (int k = 0; k < 1024; ++k) {
      Eigen::VectorXd x(n);
      for (int j = 0; j < n; ++j) x(j) = u(rng);
      xs.push_back(x);
    }
  }
  const Eigen::VectorXd& next() { return xs[i++ & 1023]; }
};

void BM_Forward(benchmark::State& state) {
  FnnNetwork net = make_network(static_cast<int>(state.range(0)));
  InputStream in(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(net.forward(in.next())(0));
  state.counters["rules"] = net.rules();
}
BENCHMARK(BM_Forward)->Arg(2)->Arg(3);

/// The 49-rule forward with each kernel (core/forward_kernel.hpp): old beside new.
void BM_ForwardKernel(benchmark::State& state) {
  const auto kernel = static_cast<ForwardKernel>(state.range(0));
  FnnNetwork net = make_network(2);
  if (!forward_kernel_supported(kernel, net.shape())) {
    state.SkipWithError("kernel not supported on this CPU");
    return;
  }
  net.set_kernel(kernel);
  InputStream in(2);
  for (auto _ : state) benchmark::DoNotOptimize(net.forward(in.next())(0));
  state.SetLabel(std::string(to_string(kernel)));
}
BENCHMARK(BM_ForwardKernel)->DenseRange(0, 2);

/// One RLS update on 49 parameters: Eigen's loops (0) or the AVX2 ones (1).
void BM_RlsUpdate(benchmark::State& state) {
  const int n = 49;
  const CombinedLearningConfig c;
  RecursiveLeastSquares rls(n, c.initial_covariance);
  if (state.range(0) == 1 && !cpu_has_avx2_fma()) {
    state.SkipWithError("no AVX2+FMA on this CPU");
    return;
  }
  rls.set_use_avx2(state.range(0) == 1);
  FnnNetwork net = make_network(2);
  InputStream in(2);
  std::vector<Eigen::VectorXd> phis;  // regressors as the SN phase sees them: p of real inputs
  for (int k = 0; k < 64; ++k) {
    net.forward(in.next());
    phis.push_back(net.normalized_firing());
  }
  Eigen::VectorXd delta(n);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rls.update(phis[k++ & 63], 0.01, c.forgetting, c.max_covariance_trace, delta));
    benchmark::DoNotOptimize(delta(0));
  }
  state.SetLabel(state.range(0) == 1 ? "avx2-fma" : "eigen");
}
BENCHMARK(BM_RlsUpdate)->DenseRange(0, 1);

/// Forward on the next input, then `update` (which learning steps to take).
template <typename Update>
void run_learning_steps(benchmark::State& state, Update update) {
  FnnNetwork net = make_network(static_cast<int>(state.range(0)));
  CombinedLearner learner(net, CombinedLearningConfig{});
  InputStream in(static_cast<int>(state.range(0)));
  Eigen::VectorXd e(1);
  for (auto _ : state) {
    const auto& x = in.next();
    e(0) = std::sin(x(0)) - net.forward(x)(0);
    benchmark::DoNotOptimize(update(learner, net, e));
  }
}

void BM_EbpStep(benchmark::State& state) {
  run_learning_steps(state, [](CombinedLearner& l, FnnNetwork& n, const Eigen::VectorXd& e) {
    return l.ebp_step(n, e).bound;
  });
}
BENCHMARK(BM_EbpStep)->Arg(2)->Arg(3);

void BM_RlsStep(benchmark::State& state) {
  run_learning_steps(state, [](CombinedLearner& l, FnnNetwork& n, const Eigen::VectorXd& e) {
    return l.sn_step(n, e).updated;
  });
}
BENCHMARK(BM_RlsStep)->Arg(2)->Arg(3);

/// Worst case of one CL step: forward, then both an EBP and an RLS update.
void BM_FullClStep(benchmark::State& state) {
  run_learning_steps(state, [](CombinedLearner& l, FnnNetwork& n, const Eigen::VectorXd& e) {
    l.ebp_step(n, e);
    return l.sn_step(n, e).updated;
  });
}
BENCHMARK(BM_FullClStep)->Arg(2)->Arg(3);

/// One controller step (FeedController::step) of each shipped controller in
/// closed loop with a small lagged plant (force = gain x delayed, lagged
/// override x depth, depth steps every 1.5 s, +-1 % noise; its own cost is a
/// few multiply-adds): the work the 8 ms controller period pays, learning
/// and identification included. 0 fnn, 1 fuzzy, 2 pi, 3 mpc.
void BM_ControllerStep(benchmark::State& state) {
  std::unique_ptr<FeedController> ctl;
  switch (state.range(0)) {
    case 0:
      ctl = std::make_unique<FnnFeedController>(FnnFeedControllerConfig{});
      break;
    case 1: {
      FnnFeedControllerConfig c;
      c.learning = false;
      ctl = std::make_unique<FnnFeedController>(c);
      break;
    }
    case 2:
      ctl = std::make_unique<PiFeedController>(PiFeedControllerConfig{});
      break;
    default:
      ctl = std::make_unique<MpcForceController>(MpcForceControllerConfig{});
      break;
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  std::array<double, 4> pipe{100.0, 100.0, 100.0, 100.0};  // 32 ms dead time at 8 ms steps
  double force = 0.0;
  double override_pct = 100.0;
  long k = 0;
  for (auto _ : state) {
    const double depth = (k / 188) % 2 == 0 ? 1.0 : 1.3;
    const double delayed = pipe[static_cast<std::size_t>(k % 4)];
    pipe[static_cast<std::size_t>(k % 4)] = override_pct;
    force += 0.08 * (2.5 * delayed * depth * (1.0 + noise(rng)) - force);
    const FeedControlOutput out = ctl->step({force, 300.0, override_pct, 0.008, true});
    override_pct = std::clamp(out.override_pct, 10.0, 250.0);
    benchmark::DoNotOptimize(override_pct);
    ++k;
  }
  state.SetLabel(std::string(ctl->name()));
}
BENCHMARK(BM_ControllerStep)->DenseRange(0, 3);

/// The same 49-rule system in fuzzylite.
struct FuzzyliteSystem {
  std::unique_ptr<fl::Engine> engine = std::make_unique<fl::Engine>();
  fl::InputVariable* e = nullptr;
  fl::InputVariable* ec = nullptr;
  fl::OutputVariable* out = nullptr;

  FuzzyliteSystem() {
    fl::fuzzylite::setMachEps(0.0);  // otherwise weak rules are dropped
    const FnnShape s = shape_for(2);
    const FnnParams p = default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0});
    auto add_input = [&](const char* name, int i) {
      auto* v = new fl::InputVariable(name, -kUniverse, kUniverse);
      // fuzzylite's Gaussian is exp(-(x-mu)^2 / (2 s^2)); ours uses sigma^2.
      for (int j = 0; j < 7; ++j) {
        v->addTerm(new fl::Gaussian(std::string(kSevenLabels[static_cast<std::size_t>(j)]), p.centre(i, j),
                                    p.sigma(i, j) / std::sqrt(2.0)));
      }
      v->setLockValueInRange(true);  // our layer B clamps to the universe as well
      engine->addInputVariable(v);
      return v;
    };
    e = add_input("e", 0);
    ec = add_input("ec", 1);
    out = new fl::OutputVariable("o", -kUniverse, kUniverse);
    for (int j = 0; j < 7; ++j) {
      out->addTerm(new fl::Constant(std::string(kSevenLabels[static_cast<std::size_t>(j)]), term_value(j, 7)));
    }
    out->setDefuzzifier(new fl::WeightedAverage("TakagiSugeno"));
    out->setAggregation(nullptr);
    engine->addOutputVariable(out);
    auto* rules = new fl::RuleBlock;
    rules->setConjunction(new fl::Minimum);
    rules->setImplication(nullptr);
    rules->setActivation(new fl::General);
    for (int a = 0; a < 7; ++a) {
      for (int b = 0; b < 7; ++b) {
        const auto then = kSevenLabels[static_cast<std::size_t>(
            kZhouTable1[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)])];
        rules->addRule(fl::Rule::parse("if e is " + std::string(kSevenLabels[static_cast<std::size_t>(a)]) +
                                           " and ec is " + std::string(kSevenLabels[static_cast<std::size_t>(b)]) +
                                           " then o is " + std::string(then),
                                       engine.get()));
      }
    }
    engine->addRuleBlock(rules);
    std::string status;
    if (!engine->isReady(&status)) throw std::runtime_error("fuzzylite engine not ready: " + status);
  }

  double eval(double x0, double x1) {
    e->setValue(x0);
    ec->setValue(x1);
    engine->process();
    return out->getValue();
  }
};

void BM_FuzzyliteProcess(benchmark::State& state) {
  FuzzyliteSystem fz;
  InputStream in(2);
  for (auto _ : state) {
    const auto& x = in.next();
    benchmark::DoNotOptimize(fz.eval(x(0), x(1)));
  }
  state.counters["rules"] = 49;
}
BENCHMARK(BM_FuzzyliteProcess);

/// Keeps every run's time so that main() can print the ratios.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") ns[r.run_name.str()] = r.GetAdjustedCPUTime();
      } else if (!ns.count(r.run_name.str())) {
        ns[r.run_name.str()] = r.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  // Same system, same answers: check before timing anything.
  {
    FuzzyliteSystem fz;
    FnnNetwork net = make_network(2);
    InputStream in(2);
    double worst = 0;
    for (int k = 0; k < 1024; ++k) {
      const auto& x = in.next();
      worst = std::max(worst, std::abs(fz.eval(x(0), x(1)) - net.forward(x)(0)));
    }
    std::printf("fuzzylite vs cncfnn on the same 49-rule system: max |difference| = %.3g over 1024 inputs\n", worst);
    if (worst > 1e-9) {
      std::fprintf(stderr, "the two systems disagree: the comparison would be meaningless\n");
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto get = [&](const char* name) {
    const auto it = reporter.ns.find(name);
    return it == reporter.ns.end() ? std::nan("") : it->second;
  };
  const double fl = get("BM_FuzzyliteProcess");
  const double fwd = get("BM_Forward/2");
  const double cl = get("BM_FullClStep/2");
  const FnnNetwork net = make_network(2);
  std::printf("\nforward kernel in use: %s; RLS loops: %s\n", std::string(to_string(net.kernel())).c_str(),
              cpu_has_avx2_fma() ? "avx2-fma" : "eigen");
  std::printf("one controller step in closed loop (CPU time; the controller period is 8 ms):\n");
  const char* const kControllers[] = {"fnn", "fuzzy", "pi", "mpc"};
  for (int c = 0; c < 4; ++c) {
    std::printf("  %-6s %9.0f ns\n", kControllers[c], get(("BM_ControllerStep/" + std::to_string(c)).c_str()));
  }
  std::printf("ratios (49 rules, CPU time):\n");
  std::printf("  fuzzylite process / cncfnn forward       = %8.1f   (goal >= 50)\n", fl / fwd);
  std::printf("  full CL step / fuzzylite process         = %8.3f   (goal < 0.5)\n", cl / fl);
  std::printf("  fuzzylite process / baseline x86-64 kernel (fixed-2x7) forward = %.1f\n",
              fl / get("BM_ForwardKernel/1"));
  return 0;
}
