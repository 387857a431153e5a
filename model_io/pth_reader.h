// Reads the float tensors of a PyTorch checkpoint written by torch.save, without
// Python or libtorch, so that users of the published ARiADNE checkpoint can import
// its weights.
//
// Format (PyTorch >= 1.6, the zip serialization; what the fixture
// ../shared/fixtures/reference/policy_state_dict.pth holds):
//
//   <archive>.pth = ZIP archive, entries usually stored (deflate is read too),
//   │               data 64-byte aligned through an extra-field padding, zip64
//   │               records for large archives
//   ├── <archive>/data.pkl   pickle (protocol 2) of the saved object; each
//   │                        tensor is _rebuild_tensor_v2(storage, offset,
//   │                        size, stride, ...) and each storage a persistent id
//   │                        ('storage', torch.FloatStorage, key, location, numel)
//   ├── <archive>/data/<key> raw storage: numel elements, little-endian
//   ├── <archive>/version    format version (not checked)
//   └── <archive>/byteorder  "little" (PyTorch >= 2.1; "big" is rejected)
//
// The pickle runs on a small virtual machine that knows the opcodes Python's
// pickler emits for torch.save of tensors, dicts, lists, tuples, numbers,
// strings, booleans and None (protocols 2 to 4), and no callable but
// collections.OrderedDict, torch._utils._rebuild_tensor_v2 and
// torch._utils._rebuild_parameter: it runs no code and reads nothing outside
// the file. An unknown opcode or callable fails with its name and offset.
//
// Storages of torch.FloatStorage are copied bit for bit; torch.DoubleStorage and
// torch.HalfStorage are converted to float (doubles rounded to nearest); other
// storage types fail. Legacy (pre-1.6) files, TorchScript archives
// (torch.jit.save) and big-endian checkpoints are not read.
#ifndef ARIADNE_MODEL_IO_PTH_READER_H_
#define ARIADNE_MODEL_IO_PTH_READER_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "model_io/named_tensor.h"

namespace ariadne::model_io {

// Reads the state_dict of the checkpoint at `path` into `out`, one NamedTensor
// per entry in the pickle's order, each gathered row-major from its storage
// (size, stride and storage offset honoured).
//
// Which dict is the state_dict:
// - `key` empty: the dict under "policy_model" when the top-level dict holds one
//   (a training checkpoint such as {"policy_model": ..., "q_net1_model": ...,
//   "policy_optimizer": ..., "episode": ...}), else the top-level dict itself
//   (torch.save(model.state_dict())).
// - `key` given: the dict under that top-level key.
// Every entry of the chosen state_dict must map a string to a tensor; the other
// entries of a checkpoint are not looked at.
//
// Returns false with a one-line message in `error` (and `out` cleared) when the
// file cannot be read (ReadFileBytes(): missing, not a regular file, larger
// than kMaxInputFileBytes) or is not such a checkpoint: a bad archive (truncated,
// corrupt, CRC mismatch where the archive has CRCs), a pickle the machine does
// not run, a missing storage, a tensor reaching outside its storage, a `key`
// that is absent (the message lists the keys there are). Never reads outside
// the file's bytes, whatever they hold.
bool ReadPthStateDict(const std::string& path, std::vector<NamedTensor>* out, std::string* error,
                      const std::string& key = "");

// Same as ReadPthStateDict, on the bytes of a checkpoint file held in memory.
// `bytes` is only read during the call.
bool ReadPthStateDictFromBytes(std::span<const uint8_t> bytes, std::vector<NamedTensor>* out,
                               std::string* error, const std::string& key = "");

}  // namespace ariadne::model_io

#endif  // ARIADNE_MODEL_IO_PTH_READER_H_
