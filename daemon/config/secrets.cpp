#include "daemon/config/secrets.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/files.hpp"
#include "daemon/config/zones_file.hpp"

namespace roboclean::config {

std::string SecretRef::describe() const {
  if (!credential.empty()) return fmt::format("credential \"{}\"", credential);
  if (!file.empty()) return fmt::format("file {}", file);
  return "nothing";
}

Result<void> check_private_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return fail(Errc::Io, fmt::format("{}: {}", path, std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) {
    return fail(Errc::Invalid, fmt::format("{}: not a regular file", path));
  }
  if ((st.st_mode & 077) != 0) {
    return fail(Errc::Invalid,
                fmt::format("{}: readable by group or others (mode {:04o}); run `chmod 600 {}`, "
                            "or use LoadCredential= in the unit",
                            path, st.st_mode & 07777, path));
  }
  // Someone else's file can be rewritten behind our back (a password swapped for a phished one).
  if (uid_t me = ::geteuid(); st.st_uid != me) {
    return fail(Errc::Invalid,
                fmt::format("{}: owned by uid {}, not by the user robocleand runs as (uid {}); run "
                            "`chown {} {}` and `chmod 600 {}`, or use LoadCredential= in the unit",
                            path, st.st_uid, me, me, path, path));
  }
  return {};
}

Result<Secret> read_secret(const SecretRef& ref, const std::string& credentials_directory) {
  std::string path;
  if (!ref.credential.empty()) {
    if (credentials_directory.empty()) {
      return fail(Errc::NotFound,
                  fmt::format("credential \"{}\": $CREDENTIALS_DIRECTORY is not set (add "
                              "LoadCredential={}:<file> to the unit)",
                              ref.credential, ref.credential));
    }
    if (ref.credential.find('/') != std::string::npos) {
      return fail(Errc::Invalid,
                  fmt::format("credential \"{}\": a name, not a path", ref.credential));
    }
    path = credentials_directory + "/" + ref.credential;
  } else {
    path = ref.file;
    if (auto ok = check_private_file(path); !ok) return std::unexpected(ok.error());
  }
  auto text = read_text_file(path);
  if (!text) return std::unexpected(text.error());
  std::string value = std::move(*text);
  while (!value.empty() && (value.back() == '\n' || value.back() == '\r'))
    value.pop_back();
  if (value.empty()) return fail(Errc::Invalid, fmt::format("{}: the secret is empty", path));
  return Secret(std::move(value));
}

}  // namespace roboclean::config
