// libFuzzer target: the reader of a dataset's metadata.json (imitation/dataset_metadata.h). The
// input is the file's text. Only gairl::Error may escape; what loaded must describe spaces that
// can be written back as Minari's space text.
#include <string>

#include "fuzz_util.h"
#include "gairl/core/error.h"
#include "gairl/imitation/dataset_metadata.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(gairl::fuzz::as_text(data, size));
  try {
    const gairl::DatasetInfo info = gairl::detail::parse_metadata(text, "metadata.json");
    gairl::fuzz::check(info.total_episodes >= 0 && info.total_steps >= 0, "negative totals loaded");
    (void)gairl::detail::space_text(info.observation_space);
    (void)gairl::detail::space_text(info.action_space);
  } catch (const gairl::Error&) {
  }
  return 0;
}
