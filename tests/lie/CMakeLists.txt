axxb_add_test(lie_test SOURCES smoke_test.cc LIBS axxb::lie)
