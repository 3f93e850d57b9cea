// The folder every report writes into (reproduce --out, simulate --report,
// tune --report, identify --report): DIR and its sub-folders, made once here.
#pragma once

#include <filesystem>
#include <initializer_list>

namespace formtune {

/// Creates `dir` and each of `subfolders` in it (those that exist are kept);
/// InputError naming the directory and the reason if one cannot be made.
void create_report_directories(const std::filesystem::path& dir,
                               std::initializer_list<const char*> subfolders);

}  // namespace formtune
