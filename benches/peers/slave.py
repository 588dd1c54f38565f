"""One FMU2Slave instance reused for every evaluation (peers ii and iii)."""

import shutil

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from common import DESIGN_VARIABLES, HORIZON, OBJECTIVES, design


class SlaveEvaluator:
    def __init__(self, fmu):
        self.model_description = read_model_description(fmu)
        self.unzipdir = extract(fmu)
        references = {v.name: v.valueReference for v in self.model_description.modelVariables}
        self.design_references = [references[name] for name in DESIGN_VARIABLES]
        self.objective_references = [references[name] for name in OBJECTIVES]
        self.slave = FMU2Slave(
            guid=self.model_description.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.model_description.coSimulation.modelIdentifier,
            instanceName="peer",
        )
        self.slave.instantiate()

    def evaluate(self, values):
        slave = self.slave
        slave.reset()
        slave.setupExperiment(startTime=0.0, stopTime=HORIZON)
        slave.setReal(self.design_references, list(values))
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=HORIZON)
        return slave.getReal(self.objective_references)

    def evaluate_index(self, index):
        return self.evaluate(design(index))

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.slave.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)
