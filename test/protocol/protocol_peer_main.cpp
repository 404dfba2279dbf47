// The test helper executable: see peer.hpp.
#include "test/protocol/peer.hpp"

int main(int argc, char** argv) {
  return tether::test::runPeer(argc, argv);
}
