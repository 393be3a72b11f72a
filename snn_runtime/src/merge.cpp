#include "snnpilot/snn/merge.hpp"

#include "snnpilot/snn/errors.hpp"

namespace snnpilot::snn {

NetworkParams merge(const NetworkParams& est, const NetworkParams& ctrl) {
  if (est.kind != NetworkKind::estimator) {
    throw SnnError("merge: the first model is a " + std::string(to_string(est.kind)) +
                   " network; pass the estimator first and the controller second");
  }
  if (ctrl.kind != NetworkKind::controller) {
    throw SnnError("merge: the second model is a " + std::string(to_string(ctrl.kind)) +
                   " network; pass the estimator first and the controller second");
  }
  est.check();
  ctrl.check();
  const NetworkSpec& es = est.spec();
  const NetworkSpec& cs = ctrl.spec();
  const NetworkSpec& ms = network_spec(NetworkKind::merged);

  NetworkParams m;
  m.kind = NetworkKind::merged;
  m.name = "merged";
  m.version = std::max(est.version, ctrl.version);
  const int n_in = static_cast<int>(ms.inputs.size());
  m.input_scale.resize(n_in);
  for (int k = 0; k < n_in; ++k) {
    const std::string& name = ms.inputs[static_cast<std::size_t>(k)].name;
    const int e = es.input_index(name);
    const int c = cs.input_index(name);
    // IMU columns keep the estimator's scaling (its first layer is unchanged); setpoints the controller's.
    m.input_scale[k] = e >= 0 ? est.input_scale[e] : ctrl.input_scale[c];
  }
  m.output_scale = ctrl.output_scale;
  m.layers = est.layers;

  const LifLayerParams& cl = ctrl.layers.at(0);
  const Matrix& wo = est.readout.w;  // n_att × N_est2
  const int n = cl.size();
  Eigen::MatrixXd w_ff = Eigen::MatrixXd::Zero(n, wo.cols());
  Eigen::MatrixXd w_in = Eigen::MatrixXd::Zero(n, n_in);
  for (int c = 0; c < ctrl.n_inputs(); ++c) {
    const std::string& name = cs.inputs[static_cast<std::size_t>(c)].name;
    const Eigen::VectorXd col = cl.w_ff.col(c).cast<double>();
    if (const int o = es.output_index(name); o >= 0) {
      // Estimator output o (deg) = y_o / out_scale; the controller reads it as deg × scale_c.
      const double gain = double(ctrl.input_scale[c]) / double(est.output_scale[o]);
      w_ff += gain * col * wo.row(o).cast<double>();
    } else if (const int k = ms.input_index(name); k >= 0) {
      const double gain = double(ctrl.input_scale[c]) / double(m.input_scale[k]);
      w_in.col(k) += gain * col;
    } else {
      throw SnnError("merge: controller input `" + name +
                     "` is neither an estimator output nor a merged input");
    }
  }
  LifLayerParams ml = cl;
  ml.w_ff = w_ff.cast<float>();
  ml.w_in = w_in.cast<float>();
  m.layers.push_back(std::move(ml));
  m.readout = ctrl.readout;
  m.check();
  return m;
}

}  // namespace snnpilot::snn
