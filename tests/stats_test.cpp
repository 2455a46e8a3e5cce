// drt-stats end to end on billiards: the CSV's documented columns with sane values, counts that do
// not depend on the thread count, and the paper's trends (Figures 17 and 18): primary rays' triangle
// tests per ray grow with the aperture, shadow rays' with the luminaire's size.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Row = std::map<std::string, std::string>;

std::vector<Row> stats(const std::string& args, const std::string& name,
                       const std::string& scene = "billiards.json --frames 20:20") {
    std::string csv = ::testing::TempDir() + "drt_stats_" + name + ".csv";
    std::string cmd = std::string(DRT_STATS_BIN) + " " + DRT_SOURCE_DIR + "/scenes/" + scene +
                      " --res 48x48 --spp 4 " + args + " --csv " + csv + " > /dev/null";
    int rc = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd;
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    std::stringstream hs(line);
    for (std::string h; std::getline(hs, h, ',');)
        header.push_back(h);
    EXPECT_EQ(line, "sweep,value,frame,ray_type,rays,packets,mean_active_lanes,triangle_tests_per_ray,"
                    "bvh_node_visits_per_ray,ns_per_ray_packet,ns_per_ray_naive,packet_speedup");
    std::vector<Row> rows;
    while (std::getline(in, line)) {
        Row r;
        std::stringstream ls(line);
        std::string cell;
        for (size_t i = 0; i < header.size(); ++i) {
            std::getline(ls, cell, ',');
            r[header[i]] = cell;
        }
        rows.push_back(r);
    }
    return rows;
}

double at(const std::vector<Row>& rows, double value, const std::string& ray, const std::string& column) {
    for (const Row& r : rows)
        if (std::stod(r.at("value")) == value && r.at("ray_type") == ray) return std::stod(r.at(column));
    ADD_FAILURE() << "no row for " << value << " " << ray;
    return 0;
}

} // namespace

TEST(Stats, ApertureSweepHasSaneColumnsAndGrowsPrimaryTests) {
    auto rows = stats("--sweep aperture --values 0,0.16 --threads 2", "aperture2");
    ASSERT_EQ(rows.size(),
              12u); // 2 values x 6 ray types (primary, shadow, reflection, refraction, diffuse, ao)
    for (const Row& r : rows) {
        if (std::stod(r.at("rays")) == 0) continue;
        EXPECT_GT(std::stod(r.at("triangle_tests_per_ray")), 0.0) << r.at("ray_type");
        double lanes = std::stod(r.at("mean_active_lanes"));
        EXPECT_GT(lanes, 0.0);
        EXPECT_LE(lanes, 16.0);
        EXPECT_GT(std::stod(r.at("ns_per_ray_packet")), 0.0);
        EXPECT_GT(std::stod(r.at("ns_per_ray_naive")), 0.0);
    }
    EXPECT_EQ(at(rows, 0, "primary", "rays"), 48.0 * 48.0 * 4.0);
    // Figure 17's trend: defocus spreads the primary rays, so each meets more of the BVH.
    EXPECT_GT(at(rows, 0.16, "primary", "triangle_tests_per_ray"),
              1.05 * at(rows, 0, "primary", "triangle_tests_per_ray"));
    // Counts do not depend on the thread count.
    auto one = stats("--sweep aperture --values 0,0.16 --threads 1", "aperture1");
    ASSERT_EQ(one.size(), rows.size());
    for (size_t i = 0; i < rows.size(); ++i)
        for (const char* c : {"rays", "packets", "triangle_tests_per_ray", "mean_active_lanes"})
            EXPECT_EQ(one[i].at(c), rows[i].at(c)) << c << " " << rows[i].at("ray_type");
}

TEST(Stats, LightSizeSweepGrowsShadowTests) {
    // Figure 18's trend: a larger luminaire spreads the shadow rays' origins. (3x its size: at this
    // resolution 1.5x grows within the statistic's noise since the balls' sharp highlights also draw
    // shadow rays from their lobes; at 128 x 128, 0 / 1.5 / 3 give 3.14 / 3.47 / 3.73 tests a ray.)
    auto rows = stats("--sweep light-size --values 0,3", "light");
    EXPECT_GT(at(rows, 3, "shadow", "triangle_tests_per_ray"),
              1.05 * at(rows, 0, "shadow", "triangle_tests_per_ray"));
}

TEST(Stats, WhittedAgainstDrtGivesBothRows) {
    auto rows = stats("--sweep whitted", "whitted");
    ASSERT_EQ(rows.size(), 12u); // 2 settings x 6 ray types
    EXPECT_GT(at(rows, 0, "primary", "triangle_tests_per_ray"), 0.0);
    EXPECT_GT(at(rows, 1, "primary", "triangle_tests_per_ray"), 0.0);
}

TEST(Stats, BadValuesAreOneErrorLine) {
    for (const char* args :
         {"--sweep aperture --values 1,x", "--sweep bogus", "--sweep aperture --frames 5:1"}) {
        std::string err = ::testing::TempDir() + "drt_stats_err.txt";
        std::string cmd = std::string(DRT_STATS_BIN) + " " + DRT_SOURCE_DIR + "/scenes/billiards.json " +
                          args + " --csv " + ::testing::TempDir() + "drt_stats_bad.csv > /dev/null 2> " + err;
        int rc = std::system(cmd.c_str());
        EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << args;
        std::ifstream in(err);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << args << ": " << text;
    }
}

TEST(Stats, DiffuseBounceAndAoSweepsCountTheirRays) {
    // The paper's question for AO and diffuse rays: their packets' lanes and traversal, per setting.
    auto bounces = stats("--sweep diffuse-bounces --values 0,2", "bounces");
    EXPECT_EQ(at(bounces, 0, "diffuse", "rays"), 0.0);
    EXPECT_GT(at(bounces, 2, "diffuse", "rays"), 48.0 * 48.0 * 4.0 * 0.5);
    EXPECT_GT(at(bounces, 2, "diffuse", "mean_active_lanes"), 12.0);
    EXPECT_GT(at(bounces, 2, "diffuse", "packet_speedup"), 0.0);
    auto ao = stats("--sweep ao-distance --values 0.5,5", "ao", "cornell.json");
    EXPECT_GT(at(ao, 0.5, "ao", "rays"), 48.0 * 48.0 * 4.0);
    EXPECT_EQ(at(ao, 0.5, "ao", "rays"), at(ao, 5, "ao", "rays")) << "the same rays, longer";
    EXPECT_GT(at(ao, 5, "ao", "triangle_tests_per_ray"), at(ao, 0.5, "ao", "triangle_tests_per_ray"));
}
