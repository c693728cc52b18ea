// The CAD library index part of the malformed-input corpus (tests/malformed/cad_library_index/):
// each file is put as <root>/caoa_library.json of a library holding one model, 03001627/m0, and
// ListCadLibrary must refuse it with an InputError naming the index. See
// src/caoa/io/malformed_corpus_test.cc for the other readers.
#include <gtest/gtest.h>

#include <string>

#include "caoa/io/cad_library.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(MalformedCorpus, CadLibraryIndex) {
  const std::string corpus = std::string(CAOA_SOURCE_DIR) + "/tests/malformed/cad_library_index";
  ScopedTempDir root;
  WriteTestFile(root.File("03001627/m0/models/model_normalized.obj"),
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  const std::string index = root.File("caoa_library.json");
  // The fixture itself is a valid library.
  WriteTestFile(index,
                "[{\"synset\": \"03001627\", \"model_id\": \"m0\", \"category\": \"chair\", "
                "\"variant\": \"chair/test\", \"symmetry\": \"__SYM_NONE\", \"split\": \"train\", "
                "\"bbox\": [0.5, 0.5, 0.5], \"center\": [0, 0, 0]}]");
  ASSERT_EQ(ListCadLibrary(root.path()).size(), 1u);

  size_t tried = 0;
  for (const std::string& file : ListFiles(corpus)) {
    WriteTestFile(index, ReadFileToString(file));
    try {
      ListCadLibrary(root.path());
      ADD_FAILURE() << file << ": accepted";
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(index), std::string::npos)
          << file << ": " << error.what();
    } catch (const std::exception& error) {
      ADD_FAILURE() << file << ": threw something else than caoa::InputError: " << error.what();
    }
    ++tried;
  }
  std::printf("[ malformed ] %zu CAD library index files, each refused with an InputError\n",
              tried);
  EXPECT_GE(tried, 10u);
}

}  // namespace
}  // namespace caoa
