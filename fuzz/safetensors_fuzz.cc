// libFuzzer target: the safetensors reader (nn/safetensors.h). The input is a file's bytes. It is
// parsed from memory and, as a file, read by load_mlp and read_safetensors_metadata, the readers
// of shipped policies and checkpoints. Only gairl::Error may escape; what parsed must write back
// to bytes that parse to the same tensors and metadata.
#include <string>

#include "fuzz_util.h"
#include "gairl/core/error.h"
#include "gairl/nn/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = gairl::fuzz::as_text(data, size);
  try {
    const gairl::SafetensorsContent c = gairl::parse_safetensors(bytes, "fuzz.safetensors");
    std::string again;
    try {
      again = gairl::serialize_safetensors(c.tensors, c.metadata);
    } catch (const gairl::ConfigError&) {
      // A name or metadata value that is not UTF-8 cannot be written (JSON text is UTF-8).
    }
    if (!again.empty()) {
      const gairl::SafetensorsContent d = gairl::parse_safetensors(again, "written.safetensors");
      gairl::fuzz::check(d.metadata == c.metadata, "metadata changed in a write and read");
      gairl::fuzz::check(d.tensors.size() == c.tensors.size(), "tensors lost in a write and read");
      for (const auto& [name, t] : c.tensors) {
        auto it = d.tensors.find(name);
        gairl::fuzz::check(it != d.tensors.end() && it->second.dtype == t.dtype &&
                               it->second.shape == t.shape && it->second.data == t.data,
                           "a tensor changed in a write and read");
      }
    }
  } catch (const gairl::Error&) {
  }
  const std::filesystem::path file = gairl::fuzz::scratch_file("model.safetensors", bytes);
  try {
    (void)gairl::read_safetensors_metadata(file);
  } catch (const gairl::Error&) {
  }
  try {
    const gairl::Mlp net = gairl::load_mlp(file);
    gairl::fuzz::check(net.num_layers() >= 1, "load_mlp returned an empty network");
  } catch (const gairl::Error&) {
  }
  return 0;
}
