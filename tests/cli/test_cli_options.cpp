// Option values every verb refuses the same way, before any work (apps/cli_common.h, check_every_option_value):
// a floating-point value that is not finite, an empty value, a negative or too large unsigned one, and a shard
// that is not two whole numbers. Each is status 2 with one error line naming the option, never the default and
// never a value wrapped round. The workspace named need not exist: the command line is refused first.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/cli/cli_workspace.h"
#include "tests/cli/run_sppnet.h"

namespace sppnet::test {
namespace {

struct Case {
  std::string args, message;
};

TEST(CliOptions, NonFiniteEmptyWrappedAndSignedValuesAreRefusedNamingTheOption) {
  const std::vector<Case> cases = {
      {"synth no-ws --turn nan", "--turn: expected a finite number, found 'nan'"},
      {"synth no-ws --shift nan", "--shift: expected a finite number, found 'nan'"},
      {"synth no-ws --shift inf", "--shift: expected a finite number, found 'inf'"},
      {"import nvm scene.nvm --images . -o no-ws --nvm-origin ''", "--nvm-origin: expected a value, found an empty one"},
      {"synth no-ws --outlier-fraction nan", "--outlier-fraction"},
      {"scene render --preset courtyard -o no-dir --test-offset nan", "--test-offset: expected a finite number"},
      {"scene render --preset courtyard -o no-dir --test-turn -nan", "--test-turn: expected a finite number"},
      {"train no-ws --lr 1e999", "--lr: expected a finite number, found '1e999'"},
      {"train no-ws --dropout ''", "--dropout: expected a value, found an empty one"},
      {"train no-ws --grid ''", "--grid: expected a value, found an empty one"},
      {"train no-ws --seed -1", "--seed: expected a non-negative whole number, found '-1'"},
      {"train no-ws --seed 99999999999999999999", "--seed: expected a whole number below 2^64"},
      {"train no-ws --steps 12x", "--steps: expected a non-negative whole number, found '12x'"},
      {"synth no-ws --seed -1", "--seed: expected a non-negative whole number"},
      {"synth no-ws --shard ''", "--shard: expected a value, found an empty one"},
      {"synth no-ws --shard 1/-2", "synth: expected --shard I/N with 0 <= I < N, found '1/-2'"},
      {"synth no-ws --shard 1/99999999999", "synth: expected --shard I/N"},
      {"scene render --preset courtyard -o no-dir --seed -1", "--seed: expected a non-negative whole number"},
      {"eval no-ws --seed -1", "--seed: expected a non-negative whole number"},
      {"localize no-ws image.png --seed -1", "--seed: expected a non-negative whole number"},
      {"viz no-ws image.png -o out.png --seed 18446744073709551616", "--seed: expected a whole number below 2^64"},
      {"--device -1 devices", "--device: expected a non-negative whole number, found '-1'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const RunResult r = sppnet(c.args);
    expect_bad_input(r, c.message);
    EXPECT_EQ(r.output.find("--help"), std::string::npos) << "one line, not a second one pointing to --help: " << r.output;
  }
}

}  // namespace
}  // namespace sppnet::test
