// What pmlab does with what is at an output path: the one policy for every
// file any command writes (AtomicFile applies it), and the check that no
// output is one of the command's own inputs.
//
//   a new path or a regular file   replaced atomically: a temporary beside it,
//                                  renamed over it on success
//   a symbolic link (a chain)      its final target is replaced atomically, the
//                                  temporary beside the target; the link stays
//   a dangling symbolic link       refused (exit 2), as `cp` refuses to write
//                                  through one: the link may be stale, and
//                                  creating its target is rarely what was meant
//   a character device or a FIFO   written directly, no temporary, no rename
//                                  (--out /dev/null; a FIFO blocks until read)
//   /dev/stdout, /dev/fd/N, ...    a name in /proc/<pid>/fd names an open
//                                  descriptor, not a file to replace: this
//                                  process's own is written through a duplicate
//                                  (sharing its offset: `--out /dev/stdout >
//                                  f` then `>> f` work as for any Unix tool);
//                                  another's is opened (a regular file is then
//                                  truncated, as a shell's `>` does)
//   a directory, a socket,         refused (UsageError, exit 2): issue 14's
//   a block device, ...            "any other kind of file"
#pragma once

#include <string>
#include <vector>

namespace pmlab {

enum class OutputMode { replace, direct };

struct OutputTarget {
  std::string path;    // as given: what messages name
  std::string target;  // replace: the name the temporary is renamed over; direct: = path
  OutputMode mode = OutputMode::replace;
  int fd = -1;            // direct: this process's descriptor the path names (/dev/stdout: 1)
  bool truncate = false;  // direct: a regular file named through another's descriptor
};

// Applies the policy above. UsageError or InputError naming `path`.
OutputTarget resolve_output(const std::string& path);

// A file a command reads or writes, with what names it in a message: "--out",
// "--scene", or "m.obj, read by --scene s.toml". An empty path is skipped.
struct NamedPath {
  std::string what, path;
};

// UsageError (exit 2), before any work, when an output is the same file
// (device and inode, links followed) as an input or as another output:
// "--out g.obj is also the input --scene". Paths that do not exist are
// skipped, and so are character devices (reading /dev/zero while writing
// /dev/null destroys nothing); a FIFO is not skipped.
void check_outputs_are_not_inputs(const std::vector<NamedPath>& outputs,
                                  const std::vector<NamedPath>& inputs);

}  // namespace pmlab
