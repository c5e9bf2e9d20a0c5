// robocleand: the RoboClean fleet service (see daemon/service/robocleand.hpp).
#include "daemon/service/robocleand.hpp"

int main(int argc, char** argv) {
  return roboclean::service::robocleand_main(argc, argv);
}
