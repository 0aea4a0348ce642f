axxb_add_test(batch_test SOURCES batch_test.cc LIBS axxb::batch)
axxb_add_test(batch_noise_test SOURCES batch_noise_test.cc LIBS axxb::batch)
