// Plain samples, the input of entropy-estimate's plain mode: whitespace- or comma-separated text,
// one row per observation ('#' comments, an optional non-numeric header line), "-" for stdin; or
// "FILE.h5:/path/to/dataset" ([N] or [N][d]). Refusals are gran::DataError naming the file.
#pragma once
#include <Eigen/Dense>

#include <string>
#include <vector>

namespace gran::samples {

// N x d, one row per observation (the entropy room's Samples). `columns` (if given and empty)
// receives the header line's names.
Eigen::MatrixXd read(const std::string& spec, std::vector<std::string>* columns = nullptr);

// The file behind a sample spec ("FILE.h5:/dataset" -> FILE.h5).
std::string file_of(const std::string& spec);

}  // namespace gran::samples
