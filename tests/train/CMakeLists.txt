# Tests of the trainer's parts (train/).
rrr_add_test(train_losses_test SOURCES losses_test.cpp DEPS rrr_train TIMEOUT 120)
