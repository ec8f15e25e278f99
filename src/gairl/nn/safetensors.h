// The safetensors file format (https://github.com/huggingface/safetensors): reading and writing
// named tensors, and saving/loading an Mlp under the names a PyTorch nn.Sequential of nn.Linear
// and activation modules gives its parameters, so that Python users can
//   sd = safetensors.torch.load_file("policy.safetensors"); module.load_state_dict(sd)
// with the module described in the file's metadata (key "mlp.torch").
//
// Layout: 8-byte little-endian header length N; N bytes of JSON
// {"__metadata__": {str: str}, name: {"dtype": "F32", "shape": [...], "data_offsets": [b, e]}, …}
// padded with spaces to a multiple of 8; then the raw little-endian tensor data, offsets relative
// to its start. Written as the reference implementation writes it: compact JSON, __metadata__
// first (keys sorted), tensors laid out by descending dtype (I64, F64, F32) then name, the header
// entries in data order.
//
// Reading validates everything and throws IoError naming the file and the problem: a truncated
// file, a header that is not JSON, an unsupported dtype, offsets outside the file or not tiling
// the data exactly, a shape that does not fit its bytes.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "gairl/nn/mlp.h"
#include "gairl/nn/tensor.h"

namespace gairl {

struct SafetensorsContent {
  TensorMap tensors;
  TensorMetadata metadata;  // the __metadata__ entry (empty if the file has none)
};

// The bytes of a safetensors file holding `tensors` (and `metadata` if non-empty).
std::string serialize_safetensors(const TensorMap& tensors, const TensorMetadata& metadata = {});
// Parses file bytes; `source` names the file in error messages.
SafetensorsContent parse_safetensors(std::string_view bytes, const std::string& source);

// Writes via a temporary file in the same directory and a rename, so a crash never leaves a
// half-written checkpoint. Creates missing parent directories. IoError if it cannot write.
void write_safetensors(const std::filesystem::path& path, const TensorMap& tensors,
                       const TensorMetadata& metadata = {});
SafetensorsContent read_safetensors(const std::filesystem::path& path);
// The __metadata__ entry only: reads the header, not the tensor data (a checkpoint's state
// without loading its replay buffer). IoError naming the file as read_safetensors does.
TensorMetadata read_safetensors_metadata(const std::filesystem::path& path);

// ---- Mlp ----
// Tensor names: prefix + "<2l>.weight" (F32 [out, in]) and prefix + "<2l>.bias" (F32 [out]) for
// linear layer l: the activation after each linear layer takes the odd indices, as in
// nn.Sequential(Linear, Tanh, Linear, Tanh, Linear). Metadata keys (all prefixed):
//   "mlp.sizes" "4,100,100,2", "mlp.hidden" "tanh", "mlp.output" "identity", "mlp.output_scale"
//   "1" (the output is scale·activation(last linear)), "mlp.torch" the PyTorch module text.
// A prefix such as "actor." lets one checkpoint file hold several networks and optimiser states.

void mlp_to_tensors(const Mlp& net, TensorMap& tensors, TensorMetadata& metadata,
                    const std::string& prefix = "");
// The architecture stored by mlp_to_tensors; IoError naming `source` if a key is missing or bad.
MlpConfig mlp_config_from_metadata(const TensorMetadata& metadata, const std::string& prefix,
                                   const std::string& source);
// Copies the parameters into `net`. Every tensor must be present with the network's shape and
// F32 dtype and finite values, and no other "<index>.weight/bias" names may exist under the
// prefix: IoError naming `source`, the tensor, and both shapes otherwise. `net` is unchanged when
// this throws.
void mlp_from_tensors(Mlp& net, const TensorMap& tensors, const std::string& prefix,
                      const std::string& source);

// One network per file, format metadata "format": "pt" as safetensors.torch writes it.
void save_mlp(const Mlp& net, const std::filesystem::path& path);
// Into an existing network whose shape must match the file (IoError otherwise; activations in
// the file's metadata, if any, must match too).
void load_mlp_into(Mlp& net, const std::filesystem::path& path);
// A new network with the architecture from the file's metadata.
Mlp load_mlp(const std::filesystem::path& path);

}  // namespace gairl
