# chuteflow::fit tests: laws, predictions, fits. All fast (seconds in Release).
chuteflow_add_test(fit_laws_test SOURCES laws_test.cpp LIBS chuteflow::fit)
chuteflow_add_test(fit_predict_test SOURCES predict_test.cpp LIBS chuteflow::fit)
chuteflow_add_test(fit_fit_test SOURCES fit_test.cpp synthetic.cpp LIBS chuteflow::fit)
# Monte Carlo checks of the fits' covariance against the spread of refits; links the report for
# the confidence band it draws.
chuteflow_add_test(fit_covariance_test SOURCES covariance_test.cpp synthetic.cpp
                   LIBS chuteflow::fit chuteflow::report)
chuteflow_add_test(fit_out_of_sample_test SOURCES out_of_sample_test.cpp synthetic.cpp
                   LIBS chuteflow::fit)
