#include "apps/selfcheck.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "apps/cli_common.h"
#include "net/gemm.h"
#include "net/reference/gemm.h"

namespace sppnet::apps {
namespace {

struct Case {
  net::GemmOp op;
  uint32_t m, n, k;
  net::GemmEpilogue e;
};

}  // namespace

void add_selfcheck_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("selfcheck", "check every GEMM kernel on this device against its Eigen twin");
  cmd->callback([] {
    rt::Context ctx;
    net::Gemm gemm(ctx);
    std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
    const Case cases[] = {
        {net::GemmOp::NT, 4096, 128, 133, {true, false, true}},   // conv0/1 forward, bias + ReLU
        {net::GemmOp::NN, 4096, 133, 128, {}},                    // conv0/1 backward-data
        {net::GemmOp::TN, 128, 133, 4096, {false, true, false}},  // conv0/1 backward-weights, accumulated
        {net::GemmOp::NT, 300, 1024, 1536, {true, false, true}},  // fc6 forward
        {net::GemmOp::NN, 97, 61, 13, {}},                        // primes
    };
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    int failures = 0;
    for (const Case& c : cases) {
      net::GemmDims d;
      d.m = c.m, d.n = c.n, d.k = c.k;
      d = d.resolved(c.op, 4);
      std::vector<float> a(d.a_extent(c.op)), b(d.b_extent(c.op)), bias(d.n), out(d.c_extent());
      for (auto* v : {&a, &b, &bias, &out})
        for (float& x : *v) x = u(rng);
      std::vector<float> want = out;
      net::reference::gemm<float>(c.op, d, a.data(), b.data(), want.data(), bias.data(), c.e);

      rt::Buffer A(ctx, a.size() * 4, "A"), B(ctx, b.size() * 4, "B"), C(ctx, out.size() * 4, "C"),
          Bias(ctx, bias.size() * 4, "bias");
      A.upload(std::span<const float>(a));
      B.upload(std::span<const float>(b));
      C.upload(std::span<const float>(out));
      Bias.upload(std::span<const float>(bias));
      rt::Recording rec(ctx);
      gemm.record(rec, c.op, d, A, B, C, c.e.bias ? &Bias : nullptr, c.e);
      rec.run();
      C.download(std::span<float>(out));
      double err = net::gemm_relative_error(out.data(), want.data(), d);
      bool ok = err <= 1e-5;
      failures += !ok;
      std::printf("  gemm %s %5u x %4u x %4u%s%s%s  rel.err %.1e  %s\n", net::gemm_op_name(c.op), c.m, c.n, c.k,
                  c.e.bias ? " +bias" : "", c.e.accumulate ? " +C" : "", c.e.relu ? " relu" : "", err,
                  ok ? "ok" : "FAIL");
    }
    std::printf(failures ? "selfcheck: %d FAILED\n" : "selfcheck: all kernels agree with their CPU twins\n", failures);
    verb_status = failures ? 1 : 0;
  });
}

}  // namespace sppnet::apps
