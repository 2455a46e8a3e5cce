#pragma once
#include <stdexcept>
#include <string>

namespace drt {

/// The one error type the project throws. It carries where the problem is (a file name, a
/// command-line option, "embree") and a plain message; apps print `what()` as one line.
class Error : public std::runtime_error {
  public:
    Error(const std::string& where, const std::string& message)
        : std::runtime_error(where.empty() ? message : where + ": " + message), where_(where),
          message_(message) {}
    const std::string& where() const { return where_; }
    const std::string& message() const { return message_; }

  private:
    std::string where_;
    std::string message_;
};

} // namespace drt
