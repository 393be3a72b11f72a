<?xml version="1.0"?>
<!-- The trainer component's parameters: paramgen (common/gen) makes TrainerParams and its declaration
     table from this file. -->
<params struct="TrainerParams" namespace="snnpilot::trainer" binding="trainer_binding"
        doc="What the trainer component is configured with.">
  <enumtype name="StartFrom" values="flying|last" doc="where the first round starts: the network on `weights_flying`, or the last model in dataset_dir"/>
  <enumtype name="Fleet" values="shared|per_vehicle" doc="with several vehicles: one model for all, or one each"/>
  <string name="dataset_dir" member="dataset_dir" required="true" doc="folder of the append-only dataset (Train/, Validation/; with `vehicles`, one subfolder per vehicle)"/>
  <string name="recipe" member="recipe" required="true" doc="training recipe XML (a relative path not found from here is looked up in the project: trainer/recipes/*.xml)"/>
  <string name="set" member="set" default="" doc="recipe overrides, `key=value;key=value` (epochs is per training round)"/>
  <int name="min_new_samples" member="min_new_samples" type="std::uint64_t" default="15000" unit="samples" min="1" max="1e9" doc="retrain after this many new samples (30 s at 500 Hz; a fleet model counts every vehicle's)"/>
  <int name="chunk_samples" member="chunk_samples" default="3000" unit="samples" min="100" max="1e9" doc="rows per dataset file (6 s at 500 Hz: validation data from the first 30 s)"/>
  <int name="validation_period" member="validation_period" default="5" unit="chunks" min="2" max="1000" doc="every this-many-th chunk is validation data"/>
  <enum name="start_from" member="start_from" type="StartFrom" names="kStartFromNames" default="flying" doc="flying: wait for the network on `weights_flying` and fine-tune it; last: the last published model in dataset_dir, else a fresh network"/>
  <int name="check_runs" member="check_runs" default="10" unit="runs" min="0" max="100" doc="seeded attitude step tests the candidate and the flying network fly before a candidate goes up (0: validation loss alone; an estimator trainer needs 0)"/>
  <int name="check_seed" member="check_seed" type="std::uint64_t" default="50001" min="0" max="1e9" doc="seed of the first check run (then +1, +2, ...)"/>
  <string name="private_key" member="private_key" default="" doc="Ed25519 secret key file (snnpilot keygen): published blobs are signed with it"/>
  <string name="vehicles" member="vehicles" default="" doc="the vehicles this trainer serves, `cf1, cf2` (their rt/&lt;vehicle&gt;/sample, weights_flying and weights); empty: the pipeline's own vehicle"/>
  <enum name="fleet" member="fleet" type="Fleet" names="kFleetNames" default="shared" doc="with several vehicles: shared (one model from every vehicle's samples, sent to all) or per_vehicle (one model each, from its own samples)"/>
</params>
