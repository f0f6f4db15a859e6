import java.io.BufferedReader;
import java.io.BufferedWriter;
import java.io.InputStreamReader;
import java.io.OutputStreamWriter;
import java.io.PrintWriter;
import java.util.ArrayList;
import java.util.List;
import weka.classifiers.trees.REPTree;
import weka.core.Attribute;
import weka.core.FastVector;
import weka.core.Instance;
import weka.core.Instances;

/**
 * A forest of WEKA REPTrees over (state features, action) rows, driven through standard
 * input and output by benchmarks/reptree_reference.py: the tree learner of the
 * PolicyBoost authors' code (REPTree with WEKA's defaults and depth 100, the action a
 * nominal attribute), so that the benchmark can put it where agents.potential puts
 * LightGBM.
 *
 * Arguments: the number of state features d and of actions k. Commands, one per line:
 *   FIT n       then n rows "x_1 ... x_d a y": fits one tree to the labels y, appends
 *               it, answers "OK <nodes>";
 *   PRED n s u  then n rows "x_1 ... x_d": answers n rows of k sums, the outputs of
 *               trees s to u - 1 for every action.
 * Numbers are written by Java's Double.toString and read with Double.parseDouble, which
 * round-trip every double, as Python's repr and float do.
 */
public class RepTreeForest {
    public static void main(String[] args) throws Exception {
        int d = Integer.parseInt(args[0]);
        int k = Integer.parseInt(args[1]);
        FastVector attributes = new FastVector();
        for (int i = 0; i < d; i++) {
            attributes.addElement(new Attribute("x" + i));
        }
        FastVector actions = new FastVector(k);
        for (int a = 0; a < k; a++) {
            actions.addElement(Integer.toString(a));
        }
        attributes.addElement(new Attribute("action", actions));
        attributes.addElement(new Attribute("label"));
        Instances header = new Instances("rows", attributes, 0);
        header.setClassIndex(d + 1);

        List<REPTree> trees = new ArrayList<REPTree>();
        BufferedReader in = new BufferedReader(new InputStreamReader(System.in), 1 << 20);
        PrintWriter out = new PrintWriter(new BufferedWriter(new OutputStreamWriter(System.out), 1 << 20));
        String line;
        while ((line = in.readLine()) != null) {
            String[] command = line.trim().split(" ");
            if (command[0].equals("FIT")) {
                int n = Integer.parseInt(command[1]);
                Instances data = new Instances(header, n);
                for (int r = 0; r < n; r++) {
                    data.add(new Instance(1.0, parse(in.readLine(), d + 2)));
                }
                REPTree tree = new REPTree();
                tree.setMaxDepth(100);
                tree.buildClassifier(data);
                trees.add(tree);
                out.println("OK " + tree.numNodes());
            } else if (command[0].equals("PRED")) {
                int n = Integer.parseInt(command[1]);
                int since = Integer.parseInt(command[2]);
                int until = Integer.parseInt(command[3]);
                Instance row = new Instance(d + 2);
                row.setDataset(header);
                StringBuilder answer = new StringBuilder();
                for (int r = 0; r < n; r++) {
                    double[] state = parse(in.readLine(), d);
                    for (int i = 0; i < d; i++) {
                        row.setValue(i, state[i]);
                    }
                    for (int a = 0; a < k; a++) {
                        row.setValue(d, (double) a);
                        double sum = 0;
                        for (int t = since; t < until; t++) {
                            sum += trees.get(t).classifyInstance(row);
                        }
                        answer.append(Double.toString(sum)).append(a + 1 < k ? ' ' : '\n');
                    }
                }
                out.print(answer);
            } else {
                throw new IllegalArgumentException("unknown command " + command[0] + ": expected FIT or PRED");
            }
            out.flush();
        }
    }

    private static double[] parse(String line, int width) {
        String[] fields = line.trim().split(" ");
        double[] values = new double[width];
        for (int i = 0; i < width; i++) {
            values[i] = Double.parseDouble(fields[i]);
        }
        return values;
    }
}
