// Finding the six face files of a cube by their names (io.h lists the namings).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <tuple>

#include "image/io_faces.h"

namespace sphc {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kFaceExtensions[] = {".exr", ".hdr", ".pfm", ".png", ".jpg", ".jpeg",
                                                ".tif", ".tiff", ".webp", ".tga", ".bmp"};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool is_face_extension(const std::string& extension) {
  const std::string e = lower(extension);
  return std::find(std::begin(kFaceExtensions), std::end(kFaceExtensions), e) != std::end(kFaceExtensions);
}

// One way to read a file name as a face: naming, face, prefix, extension.
struct FaceNameMatch {
  const FaceNaming* naming;
  int face;
  std::string prefix, extension;
};

std::vector<FaceNameMatch> face_name_matches(const fs::path& file) {
  std::vector<FaceNameMatch> matches;
  const std::string extension = file.extension().string();
  if (!is_face_extension(extension)) return matches;
  const std::string stem = file.stem().string(), stem_lower = lower(stem);
  for (const FaceNaming& naming : face_namings()) {
    for (int g = 0; g < kCubeFaces; ++g) {
      const std::string_view token = naming.tokens[g];
      if (stem_lower.size() >= token.size() && stem_lower.ends_with(token)) {
        matches.push_back({&naming, g, stem.substr(0, stem.size() - token.size()), extension});
      }
    }
  }
  return matches;
}

// Face-set candidates of a folder keyed by (naming, prefix, extension).
struct Candidate {
  std::array<std::string, 6> files;
  int count = 0;
  bool duplicate = false;  // two files for one face (names differing only in case)
};
using CandidateKey = std::tuple<std::string_view, std::string, std::string>;

Result<std::map<CandidateKey, Candidate>> scan_folder(const std::string& folder) {
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) return Status::Io(folder + ": cannot list the folder: " + ec.message());
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : it) {
    if (entry.is_regular_file(ec)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());  // directory order is not deterministic
  std::map<CandidateKey, Candidate> candidates;
  for (const fs::path& file : files) {
    for (const FaceNameMatch& m : face_name_matches(file)) {
      Candidate& c = candidates[CandidateKey{m.naming->name, m.prefix, lower(m.extension)}];
      if (!c.files[m.face].empty()) {
        c.duplicate = true;
        continue;
      }
      c.files[m.face] = file.string();
      ++c.count;
    }
  }
  return candidates;
}

std::string describe(const CandidateKey& key) {
  return "naming " + std::string(std::get<0>(key)) + " \"" + std::get<1>(key) + "*" + std::get<2>(key) + "\"";
}

// The one complete candidate among `keys`, or an error naming the problem.
Result<FaceSet> choose(const std::string& where, const std::map<CandidateKey, Candidate>& candidates,
                       const std::vector<CandidateKey>& keys) {
  std::vector<CandidateKey> complete;
  for (const CandidateKey& key : keys) {
    if (candidates.at(key).count == kCubeFaces) complete.push_back(key);
  }
  if (complete.size() > 1) {
    std::string list;
    for (const CandidateKey& key : complete) list += (list.empty() ? "" : ", ") + describe(key);
    return Status::BadImage(where + ": conflicting face sets (" + list + "); keep one set per folder");
  }
  if (complete.empty()) {
    if (keys.empty()) {
      return Status::BadImage(where + ": no face files (names like px.exr, posx, positive_x, right, rt or mx)");
    }
    const CandidateKey* best = &keys[0];
    for (const CandidateKey& key : keys) {
      if (candidates.at(key).count > candidates.at(*best).count) best = &key;
    }
    const Candidate& c = candidates.at(*best);
    const FaceNaming* naming = find_face_naming(std::get<0>(*best));
    std::string missing;
    for (int g = 0; g < kCubeFaces; ++g) {
      if (c.files[g].empty()) {
        missing += (missing.empty() ? "" : ", ") + face_file_name(*naming, g, std::get<1>(*best), std::get<2>(*best));
      }
    }
    return Status::BadImage(where + ": incomplete face set (" + describe(*best) + "): missing " + missing);
  }
  const Candidate& c = candidates.at(complete[0]);
  if (c.duplicate) {
    return Status::BadImage(where + ": two files for one face in " + describe(complete[0]) + " (names differ only in case)");
  }
  FaceSet set;
  set.naming = find_face_naming(std::get<0>(complete[0]));
  set.folder = where;
  set.prefix = std::get<1>(complete[0]);
  set.files = c.files;
  set.extension = fs::path(c.files[0]).extension().string();
  return set;
}

}  // namespace

std::string face_file_name(const FaceNaming& naming, int g, const std::string& prefix, const std::string& extension) {
  return prefix + std::string(naming.tokens[g]) + extension;
}

bool has_face_file_name(const std::string& file) { return !face_name_matches(fs::path(file)).empty(); }

Result<FaceSet> find_face_set_in_folder(const std::string& folder) {
  Result<std::map<CandidateKey, Candidate>> candidates = scan_folder(folder);
  if (!candidates) return candidates.status();
  std::vector<CandidateKey> keys;
  for (const auto& [key, candidate] : *candidates) keys.push_back(key);
  return choose(folder, *candidates, keys);
}

Result<FaceSet> find_face_set_of_file(const std::string& file) {
  const fs::path path(file);
  const std::vector<FaceNameMatch> matches = face_name_matches(path);
  if (matches.empty()) {
    return Status::BadImage(file + ": not a face file name (names like px.exr, posx, positive_x, right, rt or mx)");
  }
  const std::string folder = path.has_parent_path() ? path.parent_path().string() : std::string(".");
  Result<std::map<CandidateKey, Candidate>> candidates = scan_folder(folder);
  if (!candidates) return candidates.status();
  std::vector<CandidateKey> keys;
  for (const FaceNameMatch& m : matches) {
    CandidateKey key{m.naming->name, m.prefix, lower(m.extension)};
    if (candidates->count(key)) keys.push_back(key);
  }
  return choose(file, *candidates, keys);
}

}  // namespace sphc
