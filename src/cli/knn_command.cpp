// PLACEHOLDER: being written; replaced before this lands.
#include "cli_common.h"

namespace pmlab::cli {

void add_knn_command(CLI::App&) {}

}  // namespace pmlab::cli
