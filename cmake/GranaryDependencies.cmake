# Every dependency comes from Debian 12 packages (tools/install-deps.sh installs them).
# Only what some target links today is found here; heavy ones (VTK) are found by the
# folders that need them so that ordinary targets never see their headers.
find_package(fmt CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(TBB 2021 CONFIG REQUIRED COMPONENTS tbb)
