// Pose logs (t, x, y, psi) and segmented identification logs (docs/formats.md
// §4 with a `segment` column) as files: what `formtune log from-poses` reads
// and writes and what `identify` reads. The structs and the conversion are
// formtune/tuning/identification/pose_log.hpp.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "formtune/formats/identification_log.hpp"
#include "formtune/tuning/identification/pose_log.hpp"

namespace formtune {

/// Reads a pose log: CSV with columns t, x, y, psi (any order, others ignored),
/// `#` comments, t strictly increasing, at least 10 rows. Throws InputError as
/// read_csv_columns.
PoseLog read_pose_log(const std::string& path);

/// Writes a pose log: the comment lines, the header t,x,y,psi, one row per pose
/// (round-trip exact numbers).
void write_pose_log(std::ostream& out, const PoseLog& poses,
                    const std::vector<std::string>& comments = {});

/// Writes the segments as one log (docs/formats.md §4) with the columns
/// t,u_ref,w_ref,u,w,segment (segment = 1, 2, ...).
void write_segmented_log(std::ostream& out, const std::vector<IdentificationLog>& segments,
                         const std::vector<std::string>& comments = {});

/// Reads an identification log and splits it into its segments when it has a
/// `segment` column (numbers that do not decrease; a change starts a new
/// experiment), else returns it whole. Each part is named FILE#SEGMENT and must
/// have at least kMinLogSamples samples.
std::vector<IdentificationLog> read_identification_logs(const std::string& path);

}  // namespace formtune
