// Input files (scenes, OBJ meshes, experiments) are read only from regular files, whole, up to
// a stated size. A FIFO, device or socket named as an input is refused at once by name: the
// file is opened non-blocking (a FIFO with no writer would block open() forever, /dev/zero
// would be read until memory runs out) and checked with fstat before a byte is read. Memory
// taken is the file's size as fstat reports it, never more.
#pragma once
#include <cstdint>
#include <string>

namespace rad {

// The largest input file read: 1 GiB (docs/scene-format.md, "Input files").
constexpr uint64_t kMaxInputBytes = uint64_t(1) << 30;

// Reads the whole regular file at `path`. `shown` names it in messages (empty: `path`);
// `where` is put in front of them ("scene.json: /surfaces/2/mesh/file: "). Throws InputError
// ("x.json: cannot read file: it is a FIFO (named pipe), not a regular file ...", or with
// `where`: "s.json: /surfaces/2/mesh/file: cannot read 'x.obj': it is ...") for a special file,
// a directory, a file over `limit` bytes, or a failed open or read.
std::string readInputFile(const std::string& path, const std::string& where = "", const std::string& shown = "",
                          uint64_t limit = kMaxInputBytes);

// "a FIFO (named pipe)", "a character device", ... for a st_mode; "a regular file" for one.
const char* fileKind(unsigned mode);

}  // namespace rad
