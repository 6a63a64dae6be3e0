// graspflow keygen and graspflow spy: the LCM tooling around a run (docs/lcm.md).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

#include "bus/bus.h"
#include "bus/signing.h"
#include "cli/commands.h"
#include "engine/log.h"

namespace graspflow::cli {

int keygen(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    log_note(path + ": cannot create the key file (" + std::string(strerror(errno)) +
             "); an existing key is never overwritten");
    return 1;
  }
  const auto text = bus::CommandKey::generate_file_text();
  if (!text) {
    ::close(fd);
    ::unlink(path.c_str());
    log_note(path + ": " + text.message());
    return 1;
  }
  const bool ok = ::write(fd, text->data(), text->size()) == static_cast<ssize_t>(text->size());
  ::close(fd);
  if (!ok) {
    log_note(path + ": cannot write the key");
    return 1;
  }
  return 0;
}

int spy(const std::string& url) {
  const char* jar_env = std::getenv("GRASPFLOW_MSGS_JAR");
  const std::string jar = jar_env && *jar_env ? jar_env : GRASPFLOW_MSGS_JAR;
  if (access(jar.c_str(), R_OK) != 0) {
    log_note(jar + ": the jar of graspflow's LCM types is missing (it is built with graspflow; "
             "GRASPFLOW_MSGS_JAR names another)");
    return 1;
  }
  // lcm-spy finds message types on its class path. Debian's lcm-spy passes -Xincgc, which
  // Java 17 refuses unless told to ignore options it does not know.
  std::string classpath = jar;
  if (const char* cp = std::getenv("CLASSPATH"); cp && *cp) classpath += std::string(":") + cp;
  setenv("CLASSPATH", classpath.c_str(), 1);
  std::string java_options = "-XX:+IgnoreUnrecognizedVMOptions";
  if (const char* o = std::getenv("JDK_JAVA_OPTIONS"); o && *o) java_options += std::string(" ") + o;
  setenv("JDK_JAVA_OPTIONS", java_options.c_str(), 1);
  const std::string url_arg = "--lcm-url=" + (url.empty() ? std::string(bus::kDefaultUrl) : url);
  execlp("lcm-spy", "lcm-spy", url_arg.c_str(), static_cast<char*>(nullptr));
  log_note("cannot start lcm-spy (" + std::string(strerror(errno)) + "): install liblcm-java and libjchart2d-java");
  return 1;
}

}  // namespace graspflow::cli
